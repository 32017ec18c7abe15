// Part of the Riccati stack compiled once, in four units that compile in parallel: for
// tfc's own programs (CMake target tfc_riccati) and, installed, for a consumer's
// (tfc::riccati, cmake/tfcConfig.cmake.in). Units that link it are built with
// TFC_PRECOMPILED_RICCATI and do not instantiate the stack (include/tfc/linalg/care.hpp).
// This unit: the fixed-size designs' heap-free doubling, on stack-stored matrices.
#define TFC_INSTANTIATE_RICCATI
#define TFC_RICCATI_UNIT_DOUBLING
#include <tfc/linalg/riccati_doubling.hpp>

template std::optional<tfc::detail::DoublingSolution<double, tfc::detail::bounded_size>>
tfc::detail::riccati_by_bounded_doubling<double>(
    bool, const tfc::detail::BoundedMatrix<double>&, const tfc::detail::BoundedMatrix<double>&,
    const tfc::detail::BoundedMatrix<double>&, const tfc::detail::BoundedMatrix<double>&,
    const tfc::detail::BoundedMatrix<double>&, const tfc::RiccatiOptions&);
