# Package lists for tools/check and tools/bench-report, and the code that installs them.
# Sourced, not run.

gimbal_packages_build=(cmake g++ make libxsimd-dev libtbb-dev libgtest-dev)
gimbal_packages_bench=(libbenchmark-dev libeigen3-dev libglm-dev python3)
gimbal_packages_fuzz=(clang-14 libfuzzer-14-dev libclang-rt-14-dev)
gimbal_packages_accuracy=(libmpfr-dev)

# gimbal_require_packages GROUP...: installs (as root, with apt-get) or names the missing packages.
gimbal_require_packages() {
  local missing=() group pkg
  for group in "$@"; do
    local -n list="gimbal_packages_${group}"
    for pkg in "${list[@]}"; do
      dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
    done
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null; then
    echo "installing: ${missing[*]}" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  else
    echo "missing packages: ${missing[*]}" >&2
    echo "install them with: sudo apt-get install ${missing[*]}" >&2
    return 1
  fi
}
