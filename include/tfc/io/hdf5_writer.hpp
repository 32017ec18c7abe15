#pragma once
/// \file
/// The samples of a run as HDF5 (Debian's libhdf5-dev): one dataset "timeseries" of
/// rows x columns doubles, extended as rows come, and its column names in the dataset
/// "columns" (an attribute holds at most 64 kB: 70 000 names do not fit). Chunks of at
/// most 512 kB (up to 1 024 columns by 64 to 4 096 rows): one column of a large run is read
/// without the rest, and the rows waiting for their chunk stay few. Python:
///   f = h5py.File("timeseries.h5")
///   pandas.DataFrame(f["timeseries"][:], columns=f["columns"].asstr()[:])

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "tfc/io/table_writer.hpp"

namespace tfc::io {

class Hdf5Writer final : public TableWriter {
 public:
  Hdf5Writer(const std::filesystem::path& path, const std::vector<std::string>& columns,
             std::vector<std::size_t> kept = {})
      : TableWriter(columns, std::move(kept)), path_(path) {
    // A file whose close failed (a full disk) stays in HDF5's tables, and HDF5's own exit
    // handler then crashes closing it again (1.10, rc 139): the writer closes its files
    // itself, so the handler is not needed. Effective only before HDF5 first starts.
    static const bool no_exit_handler = (H5dont_atexit(), true);
    (void)no_exit_handler;
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are thrown here, not printed by HDF5
    try {
      open();
    } catch (...) {
      release();
      throw;
    }
  }
  ~Hdf5Writer() override { release(); }

  void write(const double* row) override {
    for (std::size_t i : kept()) buffer_.push_back(row[i]);
    if (buffer_.size() >= std::size_t(chunk_[0]) * names().size()) flush();
  }
  void close() override {
    flush();
    const bool ok = release();
    if (!ok) throw OutputError(ErrorCode::invalid_argument, "cannot write " + path_.string() + " (closing it failed)");
  }

 private:
  void open() {
    const hsize_t width = names().size();
    const hsize_t chunk_width = std::min<hsize_t>(std::max<hsize_t>(width, 1), 1024);
    chunk_ = {std::clamp<hsize_t>(65536 / chunk_width, 1, 4096), chunk_width};
    file_ = check(H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create");
    const std::array<hsize_t, 2> dims{0, width}, max{H5S_UNLIMITED, width};
    const hid_t space = check(H5Screate_simple(2, dims.data(), max.data()), "create the dataspace of");
    const hid_t properties = check(H5Pcreate(H5P_DATASET_CREATE), "set up");
    check(H5Pset_chunk(properties, 2, chunk_.data()), "chunk");
    dataset_ = H5Dcreate2(file_, "timeseries", H5T_IEEE_F64LE, space, H5P_DEFAULT, properties, H5P_DEFAULT);
    H5Pclose(properties);
    H5Sclose(space);
    check(dataset_, "create the dataset in");
    write_names();
    buffer_.reserve(std::size_t(chunk_[0] * width));
  }
  hid_t check(hid_t id, const char* what) const {
    if (id < 0) throw OutputError(ErrorCode::invalid_argument, std::string("HDF5: cannot ") + what + " " + path_.string());
    return id;
  }
  void write_names() {
    const hid_t type = check(H5Tcopy(H5T_C_S1), "make the names of");
    H5Tset_size(type, H5T_VARIABLE);
    H5Tset_cset(type, H5T_CSET_UTF8);
    const hsize_t count = names().size();
    const hid_t space = H5Screate_simple(1, &count, nullptr);
    const hid_t list = H5Dcreate2(file_, "columns", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    std::vector<const char*> text;
    for (const auto& n : names()) text.push_back(n.c_str());
    const herr_t written = list < 0 ? -1 : H5Dwrite(list, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data());
    if (list >= 0) H5Dclose(list);
    H5Sclose(space);
    H5Tclose(type);
    check(written, "write the column names to");
  }
  void flush() {
    const hsize_t width = names().size();
    if (buffer_.empty() || width == 0) return;
    const hsize_t count = buffer_.size() / width;
    const std::array<hsize_t, 2> extent{rows_ + count, width}, start{rows_, 0}, block{count, width};
    check(H5Dset_extent(dataset_, extent.data()), "extend the dataset of");
    const hid_t file_space = check(H5Dget_space(dataset_), "select in");
    const hid_t memory = H5Screate_simple(2, block.data(), nullptr);
    herr_t status = H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, block.data(), nullptr);
    if (status >= 0) status = H5Dwrite(dataset_, H5T_NATIVE_DOUBLE, memory, file_space, H5P_DEFAULT, buffer_.data());
    H5Sclose(memory);
    H5Sclose(file_space);
    check(status, "write rows to");
    rows_ += count;
    buffer_.clear();
  }
  /// Closes what is open; false if closing failed.
  bool release() {
    bool ok = true;
    if (dataset_ >= 0) ok = H5Dclose(dataset_) >= 0 && ok;
    if (file_ >= 0) ok = H5Fclose(file_) >= 0 && ok;
    dataset_ = file_ = -1;
    return ok;
  }

  std::filesystem::path path_;
  std::array<hsize_t, 2> chunk_{};
  hid_t file_ = -1, dataset_ = -1;
  hsize_t rows_ = 0;
  std::vector<double> buffer_;
};

}  // namespace tfc::io
