#!/usr/bin/env bash
# check-machine-paths-selftest.sh SCRATCH_DIR — the test of check-machine-paths.sh: it builds two small
# trees in SCRATCH_DIR (as git work trees when git is there, so the tracked-files path is the one tested),
#  * clean: only legitimate paths (system folders, /tmp sockets, URLs, the robot's login, relative paths
#    inside the tree) — the checker must pass;
#  * planted: the same plus one planted path of each kind on a known line — the checker must fail and
#    name every planted FILE:LINE, and none of the clean files.
# The planted paths are assembled at run time from their pieces, so this script does not contain them
# (the repository check would flag it otherwise).
set -euo pipefail
scratch=${1:?usage: check-machine-paths-selftest.sh SCRATCH_DIR}
checker="$(cd "$(dirname "$0")" && pwd)/check-machine-paths.sh"
rm -rf "$scratch"
mkdir -p "$scratch"

fail() { echo "selftest: $*" >&2; exit 1; }

legitimate() {  # DIR — files every variant has
  mkdir -p "$1/docs/sub" "$1/tools"
  cat > "$1/docs/sub/ok.md" <<'TXT'
Headers in /usr/include/eigen3 and /usr/local/lib, the robot's /opt/aldebaran/bin/lola and /etc/systemd.
Sockets: /tmp/robocup, /tmp/naowalk.sock; probes: /dev/tcp/127.0.0.1/7000, /proc/self/status, /sys/class.
URLs: https://github.com/owner/root/tree/main/home/x and http://example.org/Users/guide.
On the robot: /home/nao/naowalk/bin/naowalk-module. Relative, inside: ../../tools/run.sh, ../ok2.md.
TXT
  printf '#!/bin/sh\ncd "$(dirname "$0")/.." && exec ./build/x\n' > "$1/tools/run.sh"
}

as_repo() {  # DIR — make it a git work tree with every file tracked (no commit needed for ls-files)
  if command -v git >/dev/null 2>&1; then
    git -C "$1" init -q && git -C "$1" add -A
  fi
}

# ---- clean tree: must pass
legitimate "$scratch/clean"
as_repo "$scratch/clean"
if ! out=$(bash "$checker" "$scratch/clean" 2>&1); then
  echo "$out"
  fail "the checker flags a tree with only legitimate paths"
fi

# ---- planted tree: must fail and name each planted file:line
t="$scratch/planted"
legitimate "$t"
w=work; h=home; u=Users; r=root; dots=..
mkdir -p "$t/src/model" "$t/cfg"
printf 'line one\nline two\n<!-- numbers from /%s/dev1/notes/facts.md -->\n' "$w" > "$t/src/model/a.xml"
printf '; fine\n; see /%s/alice/notes.txt\n' "$h" > "$t/cfg/b.ini"
printf 'x\ny\nz\nbuilt on /%s/bob/dev and in /%s/build\n' "$u" "$r" > "$t/c.txt"
printf 'path = "C:%sprojects%snaowalk"\n' '\\' '\\' > "$t/d.toml"
printf 'one\ntwo\nthree\nfour\n[facts](%s/elsewhere/facts.md)\n' "$dots" > "$t/e.md"
printf 'include %s/%s/%s/outside.cmake\n' "$dots" "$dots" "$dots" > "$t/src/model/f.cmake"
as_repo "$t"
if out=$(bash "$checker" "$t" 2>&1); then
  echo "$out"
  fail "the checker passes a tree with planted paths"
fi
echo "$out"
for want in src/model/a.xml:3: cfg/b.ini:2: c.txt:4: d.toml:1: e.md:5: src/model/f.cmake:1:; do
  grep -q -F -- "$want" <<<"$out" || fail "planted path at $want not reported"
done
[ "$(grep -c -F c.txt:4: <<<"$out")" -eq 2 ] || fail "c.txt:4 holds two planted paths, both must be reported"
if grep -q -E '^(docs|tools)/' <<<"$out"; then fail "a legitimate path was flagged"; fi
echo "selftest: every planted path reported, no legitimate path flagged"
