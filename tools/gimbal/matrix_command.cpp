// `gimbal matrix`: angle triples in, rotation matrices out, through the batch kernel.
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "cli.hpp"
#include "gimbal/convention.hpp"
#include "gimbal/exec.hpp"
#include "gimbal/matrix.hpp"
#include "gimbal/soa.hpp"
#include "text_io.hpp"

namespace gimbal::cli {

namespace {

constexpr option_spec matrix_options[] = {
    {"--seq", "", "SEQ", "convention: XYZ ... ZYZ intrinsic (upper case), xyz ... zyz extrinsic (required)"},
    {"--degrees", "", "", "input angles are in degrees (default: radians)"},
    {"--float", "", "", "compute in float and print 9 significant digits (default: double, 17)"},
    {"--input", "-i", "FILE", "read angles from FILE; '-' is standard input (default)"},
    {"--output", "-o", "FILE", "write matrices to FILE; '-' is standard output (default)"},
    {"--target", "", "NAME", "SIMD target: auto, scalar, sse2, avx2, avx512 (default: auto)"},
    {"--threads", "", "N", "at most N threads; 0 means all cores (default: 0)"},
};

constexpr std::string_view matrix_details =
    R"(Input: one angle triple a line, in the order of the sequence's letters (for ZYX: yaw,
pitch, roll), separated by whitespace or by commas. Blank lines and '#' comments (whole
lines or the end of a line) are skipped. Numbers are read locale-independently: decimal
with an optional sign and exponent, or inf, infinity, nan (any case). NaN or infinite
angles give a matrix of NaN. Magnitudes too small for the type read as 0.

Output: per input triple, the 9 entries of R, row-major (r00 r01 r02 r10 ... r22),
space separated, R active, right-handed, for column vectors (v' = R v). "ZYX" with
(a, b, c) is R = Rz(a) Ry(b) Rx(c); extrinsic "zyx" is R = Rx(c) Ry(b) Rz(a).

--float: angles are rounded to float after the degree conversion; an angle beyond the
float range (|x| > 3.40282347e+38 rad) is an error, not a silent infinity.

Errors: a malformed line is reported as FILE:LINE: what is wrong (FILE is <stdin> for
standard input), and no output is written. The output file is written to a temporary
file next to it and renamed over it only when the whole run succeeded: a failed run
leaves an existing file as it was. Exit status: 0 success, 2 bad usage or input,
1 internal error.

--target overrides GIMBAL_TARGET; without it the library's choice (GIMBAL_TARGET or the
best target of this CPU) is used. Results do not depend on --threads.

example:
  printf '90 0 0\n' | gimbal matrix --seq ZYX --degrees
)";

// The number after --threads: a plain unsigned decimal that fits a size_t.
std::size_t parse_thread_count(const std::string& text) {
  std::size_t count = 0;
  const char* const end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, count);
  if (text.empty() || error != std::errc{} || stop != end)
    throw user_error("gimbal matrix: --threads " + quoted(text) +
                     ": expected a whole number >= 0 (0 means all cores)");
  return count;
}

simd_target parse_target_option(const std::string& name) {
  simd_target target;
  try {
    target = gimbal::parse_target(name);
  } catch (const std::invalid_argument& e) {
    throw user_error(std::string("gimbal matrix: --target: ") + e.what());
  }
  if (!gimbal::target_supported(target))
    throw user_error("gimbal matrix: --target " + name + ": this CPU cannot run it (CPU features: " +
                     std::string(gimbal::cpu_features()) + "; see 'gimbal info')");
  return target;
}

template <real T>
int convert(const std::string& input_path, output_file& out, const convention& conv, angle_format format,
            const exec& options) {
  std::vector<std::string> errors;
  angle_columns<T> angles;
  {
    const std::string text = read_input(input_path);  // freed before the matrices are allocated
    angles = parse_angles<T>(text, input_name(input_path), format, errors);
  }
  if (!errors.empty()) {
    std::string message;
    for (const std::string& line : errors) message += line + "\n";
    message.pop_back();
    throw user_error(message);
  }
  matrix_buffer<T> matrices(angles.a.size());
  gimbal::euler_to_matrix<T>(conv, angles.a, angles.b, angles.c, matrices.planes(), options);
  const matrix_buffer<T>& result = matrices;
  write_matrices<T>(result.planes(), std::is_same_v<T, float> ? 9 : 17, out);
  out.commit();
  return exit_ok;
}

int run_matrix(const parsed_options& args) {
  const std::string* seq = args.value("--seq");
  if (seq == nullptr)
    throw user_error("gimbal matrix: --seq is required, e.g. --seq ZYX (see 'gimbal help matrix')");
  std::optional<convention> conv;
  try {
    conv = convention::parse(*seq);
  } catch (const std::invalid_argument& e) {
    throw user_error(std::string("gimbal matrix: --seq: ") + e.what());
  }

  exec options;
  if (const std::string* threads = args.value("--threads")) {
    // "At most N": asking TBB for more threads than it has makes it print a warning on stderr, so
    // the request is capped at what this process can run (0 stays "all"; results are the same).
    const auto available = static_cast<std::size_t>(std::max(1, tbb::this_task_arena::max_concurrency()));
    options.threads = std::min(parse_thread_count(*threads), available);
  }
  if (const std::string* target = args.value("--target")) {
    options.target = parse_target_option(*target);
  } else {
    try {
      (void)gimbal::active_target();  // a bad GIMBAL_TARGET fails here, before any input is read
    } catch (const std::invalid_argument& e) {
      throw user_error(std::string("gimbal: ") + e.what());
    }
  }

  const angle_format format{.degrees = args.has("--degrees")};
  const std::string* input = args.value("--input");
  const std::string* output = args.value("--output");
  // Opened first so that an unwritable output fails before a long read; nothing is visible at the
  // output path until commit().
  output_file out(output ? *output : "-");
  const std::string input_path = input ? *input : "-";
  return args.has("--float") ? convert<float>(input_path, out, *conv, format, options)
                             : convert<double>(input_path, out, *conv, format, options);
}

}  // namespace

const command matrix_command{
    .name = "matrix",
    .summary = "Convert Euler-angle triples (one a line) to rotation matrices (9 entries a line).",
    .usage = "gimbal matrix --seq SEQ [--degrees] [--float] [-i FILE] [-o FILE] [--target NAME] [--threads N]",
    .options = matrix_options,
    .details = matrix_details,
    .run = run_matrix,
};

}  // namespace gimbal::cli
