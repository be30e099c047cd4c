# Helpers of the bash tests, sourced by each (tests/cli/*.sh: . "$(dirname "$0")/lib.sh").
#   $fixtures             the shared scenario files (tests/fixtures)
#   fail MESSAGE...       print "FAIL: MESSAGE" and exit 1
#   mpi N COMMAND...      COMMAND on N ranks under $mpiexec (the test's), one OpenMP thread a rank
#   same_files A B WHAT   every output file of run directories A and B (CSV, VTK) byte for byte,
#                         and the same set of files
#   every_law DEMMAT      true when the binary compiles every contact law: a -DDEMMAT_LAWS=paper
#                         build (the sanitizers', scripts/sanitize.sh) refuses the others, and the
#                         checks of those run in the Release suite only
fixtures=$(cd "$(dirname "${BASH_SOURCE[0]}")/../fixtures" && pwd)

fail() { echo "FAIL: $*"; exit 1; }

mpi() { local n=$1; shift; OMP_NUM_THREADS=1 "$mpiexec" --allow-run-as-root --oversubscribe -np "$n" "$@"; }

same_files() {  # DIR_A DIR_B WHAT
  for f in $(cd "$1" && ls *.csv *.vtu *.vtp *.pvd *.pvtu *.pvtp 2> /dev/null); do
    cmp -s "$1/$f" "$2/$f" || fail "$3: $f differs"
  done
  [ "$(ls "$1")" = "$(ls "$2")" ] || { ls "$1" "$2"; fail "$3: different sets of files"; }
}

every_law() {
  ! "$1" check "$fixtures/push.toml" --set contact.rolling=constant 2>&1 | grep -q "compiles the paper's laws only"
}
