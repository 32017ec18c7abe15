// Part of the Riccati stack compiled once for tfc's own tests, programs and benchmarks
// (CMake target tfc_riccati, four units that compile in parallel): they are built with
// TFC_PRECOMPILED_RICCATI and link these units instead of instantiating the stack in every
// translation unit (include/tfc/linalg/care.hpp, docs/development.md).
// This unit: the CARE solver, the PBH and rank tests.
#define TFC_INSTANTIATE_RICCATI
#include <tfc/linalg/care_solver.hpp>

template tfc::RiccatiResult<double, Eigen::Dynamic> tfc::detail::care_solve<double>(
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&,
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&,
    const tfc::detail::DynamicMatrix<double>&, const tfc::RiccatiOptions&);
template std::vector<tfc::UncontrollableMode<double>> tfc::detail::uncontrollable_modes<double>(
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&, bool,
    double);
template Eigen::Index tfc::detail::numerical_rank<double>(const tfc::detail::DynamicMatrix<double>&,
                                                          double);
