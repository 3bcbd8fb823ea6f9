#!/usr/bin/env bash
# check-isa.sh "COMPILE FLAGS" FILE... — the build runs on a NAO V6, whose Intel Atom E3845 (Silvermont)
# has SSE4.2 and POPCNT but no AVX, AVX2, FMA, BMI1/2 or MOVBE: the x86-64-v2 level, not v3. Fails when
#  * the compile flags ask for more: -march=native (whatever the build machine has), -march=x86-64-v3/-v4,
#    -march=haswell and later, or an explicit -mavx*, -mfma, -mbmi*, -mf16c, -mlzcnt, -mmovbe;
#  * a FILE (object, static library, executable) contains an instruction beyond x86-64-v2: any VEX or EVEX
#    encoded instruction (objdump writes them with a leading "v": vmovaps, vfmadd231sd, …, or with a
#    ymm/zmm register) or a BMI1/BMI2/LZCNT/MOVBE instruction. tzcnt is not flagged: GCC emits it for
#    generic x86-64 as `rep bsf`, which an older CPU executes as bsf.
# Exit 77 (CTest: skipped) when objdump is missing.
set -euo pipefail
flags=${1-}
shift || true

status=0
bad_flag='(^|[[:space:]])-(march=(native|x86-64-v[34]|haswell|broadwell|skylake[a-z0-9-]*|icelake[a-z0-9-]*|znver[0-9]+|alderlake|sapphirerapids|cannonlake|tigerlake|cooperlake|cascadelake|rocketlake|raptorlake)|mavx[a-z0-9]*|mfma|mbmi2?|mf16c|mlzcnt|mmovbe)([[:space:]]|$)'
if [[ " $flags " =~ $bad_flag ]]; then
  echo "check-isa: the compile flags ask for more than x86-64-v2: '${BASH_REMATCH[0]# }' (in: $flags)"
  status=1
fi

if ! command -v objdump >/dev/null 2>&1; then
  echo "check-isa: objdump not found (binutils); instructions not checked"
  exit 77
fi

# VMX instructions also start with "v" but are not AVX (and never appear in user code; listed for clarity).
vmx='^v(err|erw|mcall|mlaunch|mresume|mxoff|mxon|mread|mwrite|mptrld|mptrst|mclear|mfunc)$'
beyond_v2='^(andn|bextr|blsi|blsmsk|blsr|bzhi|mulx|pdep|pext|rorx|sarx|shlx|shrx|lzcnt|movbe)$'
for f in "$@"; do
  if [ ! -f "$f" ]; then echo "check-isa: $f does not exist"; status=1; continue; fi
  # AT&T syntax, no raw bytes: "  addr:\tmnemonic operands"; the symbol lines say which function it is in.
  report=$(objdump -d --no-show-raw-insn "$f" | awk -v vmx="$vmx" -v v2="$beyond_v2" '
    /^[0-9a-f]+ <.*>:$/ { fn = $2 }
    /^ *[0-9a-f]+:\t/ {
      split($0, part, "\t"); insn = part[2]; split(insn, w, " "); m = w[1]
      if ((m ~ /^v/ && m !~ vmx) || insn ~ /%[yz]mm[0-9]/ || m ~ v2) {
        n++; if (n <= 10) printf "  %s in %s\n", insn, fn
      }
    }
    END { if (n > 10) printf "  ... %d instructions in all\n", n; exit n > 0 }') || {
    echo "check-isa: $f uses instructions beyond x86-64-v2 (no AVX/BMI on the V6 Atom):"
    echo "$report"
    status=1
    continue
  }
  echo "check-isa: $f: x86-64-v2 only"
done
exit $status
