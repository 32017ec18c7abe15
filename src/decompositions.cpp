// Part of the Riccati stack compiled once for tfc's own tests, programs and benchmarks
// (CMake target tfc_riccati, four units that compile in parallel): they are built with
// TFC_PRECOMPILED_RICCATI and link these units instead of instantiating the stack in every
// translation unit (include/tfc/linalg/care.hpp, docs/development.md).
// This unit: the dynamic-size Eigen decompositions and the block swaps of the ordered forms.
#define TFC_INSTANTIATE_DECOMPOSITIONS
#include <tfc/linalg/ordered_qz.hpp>

template class Eigen::RealSchur<Eigen::MatrixXd>;
template class Eigen::RealQZ<Eigen::MatrixXd>;
template class Eigen::EigenSolver<Eigen::MatrixXd>;
template class Eigen::ComplexEigenSolver<Eigen::MatrixXd>;
template class Eigen::GeneralizedEigenSolver<Eigen::MatrixXd>;
template bool tfc::detail::swap_schur_blocks<Eigen::MatrixXd>(Eigen::MatrixXd&, Eigen::MatrixXd&, Eigen::Index,
                                                              Eigen::Index, Eigen::Index);
template bool tfc::detail::swap_qz_blocks<Eigen::MatrixXd>(Eigen::MatrixXd&, Eigen::MatrixXd&, Eigen::MatrixXd&,
                                                           Eigen::MatrixXd&, Eigen::Index, Eigen::Index, Eigen::Index);
