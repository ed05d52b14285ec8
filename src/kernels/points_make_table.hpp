// Fills the point kernels' part of a kernel table for one xsimd architecture (see make_table.hpp).
#pragma once

#include <utility>

#include "euler_matrix.hpp"
#include "points.hpp"
#include "points_instances.hpp"
#include "points_table.hpp"
#include "points_vertices.hpp"
#include "table.hpp"

namespace gimbal::kernels {

template <class A, class T>
constexpr detail::point_kernels<T> make_point_kernels() {
  using detail::sequence_axes;
  detail::point_kernels<T> k{};
  k.rotate_packed[0] = &points::rotate_packed<T, A, false>;
  k.rotate_packed[1] = &points::rotate_packed<T, A, true>;
  k.rotate_soa[0] = &points::rotate_soa<T, A, false>;
  k.rotate_soa[1] = &points::rotate_soa<T, A, true>;
  k.transform_vertices = &points::transform_vertices<T, A>;
  k.rotate_each_packed = &points::rotate_each_packed<T, A>;
  k.rotate_each_soa = &points::rotate_each_soa<T, A>;
  [&]<std::size_t... S>(std::index_sequence<S...>) {
    ((k.rotate_euler_packed[S] =
          &points::rotate_euler_packed<T, A, sequence<sequence_axes[S][0], sequence_axes[S][1], sequence_axes[S][2]>>),
     ...);
    ((k.rotate_euler_soa[S] =
          &points::rotate_euler_soa<T, A, sequence<sequence_axes[S][0], sequence_axes[S][1], sequence_axes[S][2]>>),
     ...);
    ((k.instance_matrices[S][0] =
          &points::instance_matrices<T, A, sequence<sequence_axes[S][0], sequence_axes[S][1], sequence_axes[S][2]>, 0>),
     ...);
    ((k.instance_matrices[S][1] =
          &points::instance_matrices<T, A, sequence<sequence_axes[S][0], sequence_axes[S][1], sequence_axes[S][2]>, 1>),
     ...);
  }(std::make_index_sequence<12>{});
  return k;
}

}  // namespace gimbal::kernels
