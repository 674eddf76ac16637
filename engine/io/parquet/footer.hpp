// One file's footer as the reader keeps it: FileMetaData parsed at open, except the
// column chunks, each parsed on first use.
//
// Why: the footer of a wide file is almost all ColumnChunk structs (219 columns x 9 row
// groups: 1,971 of them in 182 kB), and parsing every one cost ~8 M instructions at
// open, while a scan reads the chunks of a few columns. At open they are skipped
// (which still checks their Thrift structure: see read_file_metadata_deferred), so a
// structurally corrupt footer fails at open as before; an error only parsing can see
// is raised, with the same code, message and byte offset, by the first read of that
// chunk.
//
// Thread safety: all const members may be called concurrently; only chunk() (and
// column_meta) change anything, under a mutex, once per chunk.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "engine/io/parquet/buffer.hpp"
#include "engine/io/parquet/metadata.hpp"

namespace mountscreen::io::parquet {

class Footer {
 public:
  // Parses the `size` bytes at `bytes`, the FileMetaData struct found at byte `offset`
  // of `file` (both only label errors), and keeps them: the column chunks are parsed
  // from them later. (A LargeBlock: a footer of megabytes is read into huge pages, not
  // zeroed first as a vector would be.)
  // Throws InputError `parquet-corrupt-thrift` (or what read_file_metadata throws) if
  // the bytes are not well-formed Thrift anywhere, column chunks included.
  Footer(detail::LargeBlock bytes, std::size_t size, std::string file, std::uint64_t offset);
  Footer(const Footer&) = delete;
  Footer& operator=(const Footer&) = delete;

  // Everything but the column chunks: `meta().row_groups[g].columns` is empty.
  [[nodiscard]] const FileMetaData& meta() const { return meta_; }
  [[nodiscard]] const std::string& file() const { return file_; }
  // Column chunks in row group `group`; whether chunk `chunk` has its meta_data field.
  // Known from open, without parsing.
  [[nodiscard]] std::size_t num_chunks(std::size_t group) const { return spans_.at(group).size(); }
  [[nodiscard]] bool has_meta_data(std::size_t group, std::size_t chunk) const {
    return spans_.at(group).at(chunk).has_meta_data;
  }

  // Column chunk `chunk` of row group `group`, parsed on the first call. The reference
  // stays valid as long as the Footer. Thread-safe: concurrent first calls parse once
  // and return the same object. A chunk that does not parse throws InputError (as
  // read_file_metadata would have at open), on this call and on every later one.
  // std::out_of_range for a group or chunk that does not exist.
  [[nodiscard]] const ColumnChunk& chunk(std::size_t group, std::size_t chunk) const;
  // Its ColumnMetaData; std::logic_error unless has_meta_data(group, chunk), which the
  // caller is to have checked (with a message of its own) at open.
  [[nodiscard]] const ColumnMetaData& column_meta(std::size_t group, std::size_t chunk) const;

 private:
  detail::LargeBlock bytes_;
  std::size_t size_ = 0;
  std::string file_;
  std::uint64_t offset_ = 0;
  FileMetaData meta_;
  std::vector<std::vector<ChunkSpan>> spans_;  // [row group][chunk]
  mutable std::vector<std::vector<std::unique_ptr<const ColumnChunk>>> parsed_;  // the same
  mutable std::mutex parsed_mutex_;
};

}  // namespace mountscreen::io::parquet
