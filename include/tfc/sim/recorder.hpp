#pragma once
/// \file
/// Samples named signals at a fixed output interval into a column table.

#include <string>
#include <unordered_map>
#include <vector>

#include "tfc/core/error.hpp"

namespace tfc::sim {

class Recorder {
 public:
  explicit Recorder(std::vector<std::string> columns) : columns_(std::move(columns)) {
    index_.reserve(columns_.size());
    for (std::size_t i = 0; i < columns_.size(); ++i) index_.emplace(columns_[i], i);  // the first of a name wins
  }

  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows() const { return columns_.empty() ? 0 : data_.size() / columns_.size(); }
  /// Appends one row; `values` holds one entry per column.
  void append(const std::vector<double>& values) {
    if (values.size() != columns_.size())
      throw Error(ErrorCode::invalid_argument, "recorder: row has the wrong number of values");
    data_.insert(data_.end(), values.begin(), values.end());
  }
  double at(std::size_t row, std::size_t column) const { return data_[row * columns_.size() + column]; }
  /// Row `r`: one value per column.
  const double* row(std::size_t r) const { return data_.data() + r * columns_.size(); }
  /// By name, in constant time: the metrics of 10 000 links look up 50 000 columns.
  std::size_t column_index(const std::string& name) const {
    const auto found = index_.find(name);
    if (found == index_.end()) throw Error(ErrorCode::invalid_argument, "recorder: no column named '" + name + "'");
    return found->second;
  }
  bool has_column(const std::string& name) const { return index_.count(name) > 0; }
  std::vector<double> column(const std::string& name) const {
    const std::size_t c = column_index(name);
    std::vector<double> out(rows());
    for (std::size_t r = 0; r < out.size(); ++r) out[r] = at(r, c);
    return out;
  }

 private:
  std::vector<std::string> columns_;
  std::unordered_map<std::string, std::size_t> index_;
  std::vector<double> data_;
};

}  // namespace tfc::sim
