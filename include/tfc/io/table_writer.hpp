#pragma once
/// \file
/// The samples of a run written as they come, so that a run need not hold them: CSV
/// (timeseries.csv) or, with HDF5, one 2-D dataset (timeseries.h5, tfc/io/hdf5_writer.hpp).
/// A writer takes whole rows and writes the columns it was given to keep.

#include <charconv>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "tfc/core/error.hpp"

namespace tfc::io {

class TableWriter {
 public:
  /// `columns`: the names of a row's values; `kept`: the indices written, in order (empty:
  /// all of them).
  TableWriter(const std::vector<std::string>& columns, std::vector<std::size_t> kept) : kept_(std::move(kept)) {
    if (kept_.empty()) {
      kept_.resize(columns.size());
      std::iota(kept_.begin(), kept_.end(), std::size_t(0));
    }
    for (std::size_t i : kept_) {
      if (i >= columns.size())
        throw Error(ErrorCode::invalid_argument, detail::concat("table writer: column ", i, " of ", columns.size()));
      names_.push_back(columns[i]);
    }
  }
  virtual ~TableWriter() = default;
  TableWriter(const TableWriter&) = delete;
  TableWriter& operator=(const TableWriter&) = delete;

  /// One row: a value per column of the constructor's `columns`.
  virtual void write(const double* row) = 0;
  /// Writes what is buffered and closes the file; throws on any I/O error.
  virtual void close() = 0;

 protected:
  const std::vector<std::size_t>& kept() const { return kept_; }
  const std::vector<std::string>& names() const { return names_; }

 private:
  std::vector<std::size_t> kept_;
  std::vector<std::string> names_;
};

/// CSV with a header row; numbers as printf's %.10g writes them (by std::to_chars, several
/// times faster).
class CsvWriter final : public TableWriter {
 public:
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& columns,
            std::vector<std::size_t> kept = {})
      : TableWriter(columns, std::move(kept)), path_(path), out_(path) {
    if (!out_) throw OutputError(ErrorCode::invalid_argument, "cannot open " + path.string() + " for writing");
    for (std::size_t c = 0; c < names().size(); ++c) out_ << (c ? "," : "") << names()[c];
    out_ << '\n';
  }
  void write(const double* row) override {
    line_.clear();
    char buffer[32];
    for (std::size_t c = 0; c < kept().size(); ++c) {
      if (c) line_ += ',';
      line_.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, row[kept()[c]], std::chars_format::general, 10).ptr);
    }
    line_ += '\n';
    out_.write(line_.data(), std::streamsize(line_.size()));
  }
  void close() override {
    out_.close();
    if (!out_) throw OutputError(ErrorCode::invalid_argument, "cannot write " + path_.string());
  }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
  std::string line_;
};

/// A run's table held in memory, column by column (tfc.run hands each column to numpy
/// without a copy).
struct ColumnTable {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
};

/// Keeps the rows' columns in a ColumnTable, and writes them on to a file's writer when
/// there is one.
class ColumnCapture final : public TableWriter {
 public:
  ColumnCapture(ColumnTable& table, const std::vector<std::string>& columns, std::vector<std::size_t> kept,
                std::unique_ptr<TableWriter> file)
      : TableWriter(columns, std::move(kept)), table_(table), file_(std::move(file)) {
    table_.names = names();
    table_.columns.assign(names().size(), {});
  }
  void write(const double* row) override {
    for (std::size_t c = 0; c < kept().size(); ++c) table_.columns[c].push_back(row[kept()[c]]);
    if (file_) file_->write(row);
  }
  void close() override {
    if (file_) file_->close();
  }

 private:
  ColumnTable& table_;
  std::unique_ptr<TableWriter> file_;
};

}  // namespace tfc::io
