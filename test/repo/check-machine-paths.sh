#!/usr/bin/env bash
# check-machine-paths.sh [DIR] — fails when a file of the tree names a path that exists only on the machine
# it was written on, so that a clone of the repository stands alone. DIR defaults to the repository that
# holds this script. The files checked are git's tracked files when DIR is a git work tree (what a clone
# gets), otherwise every file below DIR except .git, build* and out (a source tarball). CTest runs it as
# `repo_no_machine_paths`; `repo_no_machine_paths_selftest` plants such paths in a scratch tree and checks
# that every one is caught and nothing legitimate is.
#
# Flagged, each reported as FILE:LINE with the offending text:
#  * an absolute path under the top-level folders where build and developer machines keep their work and
#    their users (work, home, Users, root, mnt, media, Volumes) — except the robot's own login, home/nao,
#    which the Nao documentation and the V6 set-up name;
#  * a Windows drive path (a letter, a colon, a backslash);
#  * a relative path that climbs out of the repository (a chain of ../ resolved against the file's own
#    folder that leaves DIR), e.g. a folder beside the repository.
# Legitimate and not flagged: system paths (usr, etc, opt, dev, proc, sys, var), the scratch folder tmp
# (the tests' sockets and files), URLs (a path inside a URL follows a host name, not a separator), and
# relative paths that stay inside the repository.
#
# The patterns below are written so that this file does not match them itself (each folder name sits in
# a group after the slash, never written out as a path).
set -euo pipefail

root=${1:-"$(cd "$(dirname "$0")/../.." && pwd)"}
root=$(cd "$root" && pwd -P)

# A path starts at the beginning of a line or after a character that cannot be part of a path or a URL.
start='(^|[^A-Za-z0-9_.~/-])'
machine="${start}/(work|home|Users|root|mnt|media|Volumes)(/[^[:space:]\"'\`<>)]*)?"
allowed='^/(home)/nao(/|$)'  # the robot's login (NAOqi OS), where the V6 set-up installs the module
windows='(^|[^A-Za-z0-9])[A-Za-z]:(\\|\\\\)[A-Za-z0-9_]'
beside="${start}(\\.\\./)+[A-Za-z0-9_.-]*"

files=()
if git -C "$root" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  while IFS= read -r -d '' f; do files+=("$f"); done < <(git -C "$root" ls-files -z)
else
  while IFS= read -r -d '' f; do files+=("${f#./}"); done < <(
    cd "$root" && find . \( -name .git -o -name 'build*' -o -name out \) -prune -o -type f -print0)
fi

found=0
report() {  # file line kind text
  echo "$1:$2: $3: $4"
  found=$((found + 1))
}

existing=()
for f in "${files[@]}"; do [ -f "$root/$f" ] && existing+=("$f"); done  # not deleted in the work tree

# One grep per rule over all files (-H: FILE:LINE:MATCH), run in DIR so the names are relative to it.
# -a for the absolute paths: binary files (e.g. cycle logs, whose header carries an INI) are searched too.
search() { (cd "$root" && grep -H -n -o "$@" -- "${existing[@]}" || true); }
if [ "${#existing[@]}" -gt 0 ]; then
  while IFS= read -r hit; do
    f=${hit%%:*}; rest=${hit#*:}; line=${rest%%:*}; text=${rest#*:}
    path=${text#"${text%%/*}"}  # drop the separator character before the path
    [[ "$path" =~ $allowed ]] && continue
    report "$f" "$line" "absolute path of a build or developer machine" "$path"
  done < <(search -a -E -e "$machine")
  while IFS= read -r hit; do
    f=${hit%%:*}; rest=${hit#*:}
    report "$f" "${rest%%:*}" "Windows drive path" "${rest#*:}"
  done < <(search -a -E -e "$windows")
  while IFS= read -r hit; do
    f=${hit%%:*}; rest=${hit#*:}; line=${rest%%:*}; text=${rest#*:}
    rel=${text#"${text%%.*}"}  # from the first dot
    resolved=$(realpath -m -- "$(dirname "$root/$f")/$rel")
    case "$resolved/" in
      "$root"/*) ;;
      *) report "$f" "$line" "relative path leaving the repository" "$rel" ;;
    esac
  done < <(search -I -E -e "$beside")
fi

if [ "$found" -gt 0 ]; then
  echo "check-machine-paths: $found path(s) of a build or developer machine in $root (see above);" \
       "cite a file inside the repository instead" >&2
  exit 1
fi
echo "check-machine-paths: ${#files[@]} files in $root, no path of a build or developer machine"
