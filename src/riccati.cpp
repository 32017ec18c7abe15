// Part of the Riccati stack compiled once, in four units that compile in parallel: for
// tfc's own programs (CMake target tfc_riccati) and, installed, for a consumer's
// (tfc::riccati, cmake/tfcConfig.cmake.in). Units that link it are built with
// TFC_PRECOMPILED_RICCATI and do not instantiate the stack (include/tfc/linalg/care.hpp).
// This unit: the CARE solver, the pencil method it shares with the DARE, the PBH and
// rank tests.
#define TFC_INSTANTIATE_RICCATI
#define TFC_RICCATI_UNIT_CARE
#include <tfc/linalg/care_solver.hpp>

template tfc::RiccatiResult<double, Eigen::Dynamic> tfc::detail::care_solve<double>(
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&,
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&,
    const tfc::detail::DynamicMatrix<double>&, const tfc::RiccatiOptions&);
template std::vector<tfc::UncontrollableMode<double>> tfc::detail::uncontrollable_modes<double>(
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&, bool,
    double);
template tfc::RiccatiResult<double, Eigen::Dynamic> tfc::detail::solve_by_pencil<double>(
    bool, const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&,
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&,
    const tfc::detail::DynamicMatrix<double>&, double);
template Eigen::Index tfc::detail::numerical_rank<double>(const tfc::detail::DynamicMatrix<double>&,
                                                          double);
