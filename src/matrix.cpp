// gimbal::euler_to_matrix: validation, the kernel for the convention, the split over threads.
#include "gimbal/matrix.hpp"

#include <cstdint>
#include <utility>

#include "dispatch.hpp"
#include "parallel.hpp"
#include "planes.hpp"
#include "validate.hpp"

namespace gimbal {

template <real T>
void euler_to_matrix(const convention& conv, std::span<const std::type_identity_t<T>> a,
                     std::span<const std::type_identity_t<T>> b, std::span<const std::type_identity_t<T>> c,
                     matrix_planes<T> out, const exec& options) {
  constexpr const char* fn = "euler_to_matrix";
  const std::size_t n = a.size();
  const detail::arg inputs[3] = {{"a", a}, {"b", b}, {"c", c}};
  for (const auto& in : inputs) {
    detail::require_count(fn, in, n, "a");
    detail::require_data(fn, in);
  }
  std::uintptr_t starts[12];  // the 9 outputs, then the 3 inputs
  for (int e = 0; e < 9; ++e) {
    const detail::arg o(detail::matrix_out_names[e], out[e]);
    detail::require_count(fn, o, n, "a");
    detail::require_data(fn, o);
    starts[e] = o.begin();
  }
  for (int k = 0; k < 3; ++k) starts[9 + k] = inputs[k].begin();
  if (detail::any_output_overlaps(starts, 9, 12, n * sizeof(T))) [[unlikely]] {
    for (int e = 0; e < 9; ++e) {  // which pair, for the message
      const detail::arg o(detail::matrix_out_names[e], out[e]);
      for (const auto& in : inputs) detail::require_disjoint(fn, o, in);
      for (int f = 0; f < e; ++f) detail::require_disjoint(fn, o, detail::arg(detail::matrix_out_names[f], out[f]));
    }
  }
  const detail::kernel_table& table = detail::select_table(options.target);

  // Extrinsic "pqr" (a, b, c) is intrinsic "RQP" (c, b, a).
  const convention intrinsic = conv.as_intrinsic();
  if (conv.extrinsic()) std::swap(a, c);
  const auto kernel = table.of<T>().euler_to_matrix[detail::sequence_index(intrinsic)];
  // The default (exec::use_default_streaming) streams an output of at least
  // stream_threshold_bytes() only when the nine planes start at the same offset within a 4 KiB
  // page. Measured on the Zen 5 machine gimbal is tuned on (2026-12-15, N = 10^7 float, three
  // interleaved A/B runs of 11-15 repetitions, one and two threads, the machine loaded by other
  // builds): non-temporal stores ran 1.06-1.31x faster than normal ones on page-congruent planes
  // (nine std::vector<float>(10^7) are: glibc maps each, 16 B into a page), and 0.66-0.77x on a
  // matrix_buffer's planes, which soa_buffer puts at different page offsets on purpose; bench
  // rows matrix/*/avx512-stream[-pages] vs -nostream[-pages].
  const std::size_t out_bytes = 9 * n * sizeof(T);
  const bool stream = options.streaming_min_bytes == exec::use_default_streaming
                          ? out_bytes >= stream_threshold_bytes() && detail::same_page_offset(out)
                          : out_bytes >= options.streaming_min_bytes;

  detail::for_each_chunk(n, options, 2 * detail::chunk_elements, [&](std::size_t begin, std::size_t end) {
    T* planes[9];
    for (int e = 0; e < 9; ++e) planes[e] = out[e].data() + begin;
    kernel(a.data() + begin, b.data() + begin, c.data() + begin, planes, end - begin, stream);
  });
}

template void euler_to_matrix<float>(const convention&, std::span<const float>, std::span<const float>,
                                     std::span<const float>, matrix_planes<float>, const exec&);
template void euler_to_matrix<double>(const convention&, std::span<const double>, std::span<const double>,
                                      std::span<const double>, matrix_planes<double>, const exec&);

}  // namespace gimbal
