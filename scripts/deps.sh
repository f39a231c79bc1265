# Sourced by scripts/test and scripts/demo: installs with apt-get whatever Debian 12 package is missing.
# Quick when everything is there (one dpkg-query).

sportpose_packages=(
  cmake make g++ pkg-config             # build
  libopencv-dev libeigen3-dev           # OpenCV 4.6 (LMSolver, solvePnP, FileStorage), Eigen
  libnlopt-cxx-dev                      # NLopt C++ (constrained refinement, IK peer)
  libavformat-dev libavcodec-dev libavutil-dev libswscale-dev libswresample-dev ffmpeg  # libav overlay sample
  nlohmann-json3-dev libyaml-dev        # scene files (JSON, YAML) and the tools' JSON output
  libgtest-dev libbenchmark-dev         # tests and benchmarks
  doxygen texlive-binaries texlive-base # API docs (bibtex and its texmf for @cite)
  xvfb xauth xdotool                    # the annotator's window test (xvfb-run, clicks by xdotool)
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
sportpose_build() {
  local dir=$1
  shift
  mkdir -p "$dir"
  cmake -S "$SPORTPOSE_ROOT" -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" >"$dir/configure.log" 2>&1 ||
    { cat "$dir/configure.log"; return 1; }
  cmake --build "$dir" -j "$(nproc)"
}
