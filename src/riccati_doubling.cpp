// Part of the Riccati stack compiled once for tfc's own tests, programs and benchmarks
// (CMake target tfc_riccati, four units that compile in parallel): they are built with
// TFC_PRECOMPILED_RICCATI and link these units instead of instantiating the stack in every
// translation unit (include/tfc/linalg/care.hpp, docs/development.md).
// This unit: the fixed-size designs' heap-free doubling, on stack-stored matrices.
#define TFC_INSTANTIATE_RICCATI
#include <tfc/linalg/riccati_doubling.hpp>

template std::optional<tfc::detail::DoublingSolution<double, tfc::detail::bounded_size>>
tfc::detail::riccati_by_bounded_doubling<double>(
    bool, const tfc::detail::BoundedMatrix<double>&, const tfc::detail::BoundedMatrix<double>&,
    const tfc::detail::BoundedMatrix<double>&, const tfc::detail::BoundedMatrix<double>&,
    const tfc::detail::BoundedMatrix<double>&, const tfc::RiccatiOptions&);
