#include "engine/io/parquet/footer.hpp"

#include <span>
#include <stdexcept>

namespace mountscreen::io::parquet {

namespace {
constexpr const char* kWhat = "file footer";  // as errors name it
}  // namespace

Footer::Footer(detail::LargeBlock bytes, std::size_t size, std::string file, std::uint64_t offset)
    : bytes_(std::move(bytes)), size_(size), file_(std::move(file)), offset_(offset) {
  CompactReader r({static_cast<const std::uint8_t*>(bytes_.data()), size_}, file_, offset_, kWhat);
  DeferredFileMetaData d = read_file_metadata_deferred(r);
  meta_ = std::move(d.meta);
  spans_ = std::move(d.chunks);
  parsed_.resize(spans_.size());
  for (std::size_t g = 0; g < spans_.size(); ++g) parsed_[g].resize(spans_[g].size());
}

const ColumnChunk& Footer::chunk(std::size_t group, std::size_t chunk) const {
  const ChunkSpan& span = spans_.at(group).at(chunk);
  std::unique_ptr<const ColumnChunk>& parsed = parsed_[group][chunk];
  const std::lock_guard lock(parsed_mutex_);
  if (!parsed) {
    // The chunk's own bytes, labelled with their place in the file: an error names the
    // byte that a parse of the whole footer would have.
    CompactReader r(std::span<const std::uint8_t>(
                        static_cast<const std::uint8_t*>(bytes_.data()) + span.offset, span.size),
                    file_, offset_ + span.offset, kWhat);
    parsed = std::make_unique<const ColumnChunk>(read_column_chunk(r));
  }
  return *parsed;
}

const ColumnMetaData& Footer::column_meta(std::size_t group, std::size_t chunk) const {
  const ColumnChunk& c = this->chunk(group, chunk);
  if (!c.meta_data)
    throw std::logic_error("Footer::column_meta: the column chunk has no meta_data");
  return *c.meta_data;
}

}  // namespace mountscreen::io::parquet
