# Sourced by scripts/test and scripts/demo: installs with apt-get whatever Debian 12 package is missing.
# Quick when everything is there (one dpkg-query).

sportpose_packages=(
  cmake make g++ pkg-config             # build
  libopencv-dev libeigen3-dev           # OpenCV 4.6 (LMSolver, solvePnP, FileStorage), Eigen
  libnlopt-cxx-dev                      # NLopt C++ (constrained refinement, IK peer)
  libavformat-dev libavcodec-dev libavfilter-dev libavutil-dev libswscale-dev libswresample-dev ffmpeg  # libav overlay sample
  nlohmann-json3-dev libyaml-dev        # scene files (JSON, YAML) and the tools' JSON output
  libgtest-dev libbenchmark-dev         # tests and benchmarks
  doxygen texlive-binaries texlive-base # API docs (bibtex and its texmf for @cite)
  xvfb xauth xdotool                    # the annotator's window test (xvfb-run, clicks by xdotool)
  ccache                                # compiler cache: a second build of the same sources (a clean clone) is quick
)

sportpose_install_deps() {
  local missing=()
  local p
  for p in "${sportpose_packages[@]}" "$@"; do
    dpkg-query -W -f='${Status}\n' "$p" 2>/dev/null | grep -q '^install ok installed$' || missing+=("$p")
  done
  ((${#missing[@]} == 0)) && return 0
  echo "installing: ${missing[*]}"
  local sudo=()
  [[ $(id -u) -eq 0 ]] || sudo=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo[@]}" apt-get update -qq
  "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# Configure (Release unless told otherwise) and build into the folder $1; extra CMake arguments follow.
# Through ccache when it is there: with paths taken relative to the source folder (and the build folder not
# hashed into debug information), a clean clone anywhere reuses the objects of an earlier build of the same code.
sportpose_build() {
  local dir=$1
  shift
  mkdir -p "$dir"
  local launcher=()
  if command -v ccache >/dev/null; then
    export CCACHE_BASEDIR=$SPORTPOSE_ROOT CCACHE_NOHASHDIR=1
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
  cmake -S "$SPORTPOSE_ROOT" -B "$dir" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" "$@" >"$dir/configure.log" 2>&1 ||
    { cat "$dir/configure.log"; return 1; }
  cmake --build "$dir" -j "$(nproc)"
}
