#include "tiro/io/mcap.hpp"

#include <fcntl.h>
#include <lz4frame.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>

#include "tiro/io/error.hpp"

namespace tiro::io {
namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kChunkIndex = 0x08,
  kDataEnd = 0x0F,
};
constexpr std::size_t kFooterRecordBytes = 1 + 8 + 20;

/// Little-endian fields of one record, bounds-checked; errors give the file offset.
class Fields {
 public:
  Fields(const std::uint8_t* p, std::size_t n, std::uint64_t base, const std::string& path)
      : p_(p), n_(n), base_(base), path_(path) {}
  template <typename T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, p_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string str(const char* what) {
    const auto len = get<std::uint32_t>(what);
    need(len, what);
    std::string s(reinterpret_cast<const char*>(p_ + pos_), len);
    pos_ += len;
    return s;
  }
  void skip(std::uint64_t len, const char* what) {
    need(len, what);
    pos_ += len;
  }
  std::size_t pos() const { return pos_; }
  std::size_t left() const { return n_ - pos_; }
  void need(std::uint64_t len, const char* what) const {
    if (len > n_ - pos_)
      throw InputError(path_, "MCAP record at byte " + std::to_string(base_) + ": " + what +
                                  " runs past the end of the record (truncated or corrupt)");
  }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
  std::uint64_t base_;
  const std::string& path_;
  std::size_t pos_ = 0;
};

template <typename T>
void put_le(std::vector<std::uint8_t>& out, T v) {
  const auto at = out.size();
  out.resize(at + sizeof(T));
  std::memcpy(out.data() + at, &v, sizeof(T));
}
void put_str(std::vector<std::uint8_t>& out, const std::string& s) {
  put_le<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  out.insert(out.end(), s.begin(), s.end());
}
void put_record(std::vector<std::uint8_t>& out, std::uint8_t op,
                const std::vector<std::uint8_t>& content) {
  out.push_back(op);
  put_le<std::uint64_t>(out, content.size());
  out.insert(out.end(), content.begin(), content.end());
}

}  // namespace

McapReader::McapReader(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw InputError(path, std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    throw InputError(path, "not a regular file");
  }
  file_size_ = static_cast<std::uint64_t>(st.st_size);
  try {
    if (file_size_ < sizeof kMagic) throw InputError(path, "too short to be an MCAP file");
    const auto head = read_at(0, sizeof kMagic);
    if (std::memcmp(head.data(), kMagic, sizeof kMagic) != 0)
      throw InputError(path, "not an MCAP file (bad magic)");
    if (!read_summary()) linear_scan();
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

McapReader::~McapReader() {
  if (fd_ >= 0) ::close(fd_);
}

std::vector<std::uint8_t> McapReader::read_at(std::uint64_t offset, std::uint64_t size) const {
  if (offset > file_size_ || size > file_size_ - offset)
    throw InputError(path_, "MCAP: " + std::to_string(size) + " bytes at byte " +
                                std::to_string(offset) + " lie past the end of the file (" +
                                std::to_string(file_size_) + " bytes): truncated");
  std::vector<std::uint8_t> buf(size);
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::pread(fd_, buf.data() + done, size - done, offset + done);
    if (n <= 0) throw InputError(path_, "read error at byte " + std::to_string(offset + done));
    done += static_cast<std::size_t>(n);
  }
  return buf;
}

bool McapReader::read_summary() {
  // A complete file ends with Footer + magic; the footer points at the summary section.
  if (file_size_ < 2 * sizeof kMagic + kFooterRecordBytes) return false;
  const auto tail =
      read_at(file_size_ - sizeof kMagic - kFooterRecordBytes, sizeof kMagic + kFooterRecordBytes);
  if (std::memcmp(tail.data() + kFooterRecordBytes, kMagic, sizeof kMagic) != 0 ||
      tail[0] != kFooter)
    return false;  // no footer: the recording did not end cleanly; scan what is there
  Fields f(tail.data() + 9, 20, file_size_ - sizeof kMagic - kFooterRecordBytes, path_);
  const auto summary_start = f.get<std::uint64_t>("summary_start");
  if (summary_start == 0) return false;
  const std::uint64_t summary_end = file_size_ - sizeof kMagic - kFooterRecordBytes;
  if (summary_start < sizeof kMagic || summary_start > summary_end)
    throw InputError(path_, "MCAP footer: summary_start " + std::to_string(summary_start) +
                                " is outside the file");
  const auto summary = read_at(summary_start, summary_end - summary_start);
  walk_records(summary.data(), summary.size(), summary_start, false, -1, nullptr);
  // Without chunk indexes the summary cannot locate messages: fall back to the scan.
  if (chunks_.empty()) {
    schemas_.clear();
    channels_.clear();
    return false;
  }
  return true;
}

void McapReader::linear_scan() {
  // Record by record with positioned reads: a bag of many GB is never loaded whole.
  std::uint64_t pos = sizeof kMagic;
  while (pos < file_size_) {
    if (file_size_ - pos < 9)
      throw InputError(path_, "MCAP: record header at byte " + std::to_string(pos) +
                                  " is cut off (truncated file)");
    const auto head = read_at(pos, 9);
    std::uint64_t len = 0;
    std::memcpy(&len, head.data() + 1, 8);
    if (len > file_size_ - pos - 9)
      throw InputError(path_, "MCAP: record at byte " + std::to_string(pos) + " (opcode " +
                                  std::to_string(head[0]) + ") claims " + std::to_string(len) +
                                  " bytes, only " + std::to_string(file_size_ - pos - 9) +
                                  " are left (truncated or corrupt)");
    if (head[0] == kFooter) return;
    if (head[0] == kChunk) {
      add_chunk_at(pos, len);
    } else if (head[0] == kSchema || head[0] == kChannel || head[0] == kMessage) {
      const auto rec = read_at(pos, 9 + len);
      walk_records(rec.data(), rec.size(), pos, false, -1, nullptr);
    }
    pos += 9 + len;
  }
}

void McapReader::add_chunk_at(std::uint64_t record_offset, std::uint64_t content_len) {
  constexpr std::uint64_t kFixed = 8 + 8 + 8 + 4 + 4;  // times, size, crc, compression length
  const std::string where = "MCAP chunk at byte " + std::to_string(record_offset);
  if (content_len < kFixed) throw InputError(path_, where + " is too short");
  const auto head = read_at(record_offset + 9, kFixed);
  Fields f(head.data(), head.size(), record_offset, path_);
  f.skip(16, "chunk message times");
  ChunkLocation c;
  c.uncompressed_size = f.get<std::uint64_t>("chunk uncompressed_size");
  c.crc = f.get<std::uint32_t>("chunk uncompressed_crc");
  const auto name_len = f.get<std::uint32_t>("chunk compression");
  if (content_len < kFixed + name_len + 8) throw InputError(path_, where + " is too short");
  const auto rest = read_at(record_offset + 9 + kFixed, name_len + 8);
  c.compression.assign(reinterpret_cast<const char*>(rest.data()), name_len);
  std::memcpy(&c.compressed_size, rest.data() + name_len, 8);
  if (c.compressed_size != content_len - kFixed - name_len - 8)
    throw InputError(path_, where + ": its records length does not match the record's length");
  c.records_offset = record_offset + 9 + kFixed + name_len + 8;
  chunks_.push_back(c);
}

void McapReader::walk_records(const std::uint8_t* data, std::size_t size, std::uint64_t base,
                              bool in_chunk, std::int64_t chunk, const Visitor* visit) {
  std::size_t pos = 0;
  while (pos < size) {
    const std::uint64_t at = base + pos;
    if (size - pos < 9)
      throw InputError(path_, "MCAP: record header at byte " + std::to_string(at) +
                                  " is cut off (truncated file)");
    const std::uint8_t op = data[pos];
    std::uint64_t len = 0;
    std::memcpy(&len, data + pos + 1, 8);
    if (len > size - pos - 9)
      throw InputError(path_, "MCAP: record at byte " + std::to_string(at) + " (opcode " +
                                  std::to_string(op) + ") claims " + std::to_string(len) +
                                  " bytes, only " + std::to_string(size - pos - 9) +
                                  " are left (truncated or corrupt)");
    const std::uint8_t* content = data + pos + 9;
    Fields f(content, len, at, path_);
    if (op == kSchema) {
      const auto id = f.get<std::uint16_t>("schema id");
      schemas_[id] = f.str("schema name");
    } else if (op == kChannel) {
      Channel c;
      c.id = f.get<std::uint16_t>("channel id");
      const auto schema_id = f.get<std::uint16_t>("channel schema_id");
      c.topic = f.str("channel topic");
      c.message_encoding = f.str("channel message_encoding");
      if (schema_id != 0) {
        const auto s = schemas_.find(schema_id);
        if (s == schemas_.end())
          throw InputError(path_, "MCAP channel " + c.topic + " at byte " + std::to_string(at) +
                                      " refers to schema " + std::to_string(schema_id) +
                                      ", which was not defined before it");
        c.schema_name = s->second;
      }
      channels_[c.id] = c;
    } else if (op == kMessage) {
      if (len < 22)
        throw InputError(path_, "MCAP message at byte " + std::to_string(at) + " is too short");
      if (visit) {
        MessageRef ref;
        ref.channel = f.get<std::uint16_t>("message channel_id");
        f.get<std::uint32_t>("message sequence");
        ref.log_time_ns = f.get<std::uint64_t>("message log_time");
        f.get<std::uint64_t>("message publish_time");
        ref.chunk = chunk;
        ref.offset = in_chunk ? pos + 9 + 22 : at + 9 + 22;
        ref.size = len - 22;
        if (!channels_.count(ref.channel))
          throw InputError(path_, "MCAP message at byte " + std::to_string(at) + " is on channel " +
                                      std::to_string(ref.channel) +
                                      ", which was not defined before it");
        (*visit)(ref, content + 22, len - 22);
      } else if (!in_chunk) {
        loose_messages_.push_back({at, len});
      }
    } else if (op == kChunkIndex && !in_chunk) {
      // Summary: the chunk's own header is read from where the index points.
      f.get<std::uint64_t>("chunk index message_start_time");
      f.get<std::uint64_t>("chunk index message_end_time");
      const auto chunk_offset = f.get<std::uint64_t>("chunk_start_offset");
      const auto chunk_length = f.get<std::uint64_t>("chunk_length");
      if (chunk_length < 9 || chunk_offset < sizeof kMagic)
        throw InputError(path_, "MCAP chunk index at byte " + std::to_string(at) +
                                    " points at an impossible chunk");
      const auto rec = read_at(chunk_offset, 9);
      std::uint64_t rec_len = 0;
      std::memcpy(&rec_len, rec.data() + 1, 8);
      if (rec[0] != kChunk || rec_len != chunk_length - 9)
        throw InputError(path_, "MCAP chunk index at byte " + std::to_string(at) +
                                    " points at byte " + std::to_string(chunk_offset) +
                                    ", which is not a chunk of that length (corrupt summary)");
      add_chunk_at(chunk_offset, rec_len);
    } else if (op == kFooter && !in_chunk) {
      return;  // the footer ends the file (the trailing magic follows)
    }
    pos += 9 + len;
  }
}

std::vector<std::uint8_t> McapReader::decompress(const ChunkLocation& c) const {
  auto packed = read_at(c.records_offset, c.compressed_size);
  // Bound what a corrupt header can make us allocate: MCAP writers keep chunks at a few MB.
  constexpr std::uint64_t kMaxChunkBytes = 1ull << 31;
  if (c.uncompressed_size > kMaxChunkBytes)
    throw InputError(path_, "MCAP chunk at byte " + std::to_string(c.records_offset) + " claims " +
                                std::to_string(c.uncompressed_size) +
                                " uncompressed bytes (corrupt)");
  std::vector<std::uint8_t> out;
  const std::string where = "MCAP chunk at byte " + std::to_string(c.records_offset);
  if (c.compression.empty()) {
    out = std::move(packed);
    if (out.size() != c.uncompressed_size)
      throw InputError(path_, where + ": uncompressed chunk size does not match its header");
  } else if (c.compression == "zstd") {
    out.resize(c.uncompressed_size);
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), packed.data(), packed.size());
    if (ZSTD_isError(n) || n != out.size())
      throw InputError(path_, where + ": zstd: " +
                                  (ZSTD_isError(n) ? std::string(ZSTD_getErrorName(n))
                                                   : "size does not match the chunk header"));
  } else if (c.compression == "lz4") {
    out.resize(c.uncompressed_size);
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
      throw InputError(path_, where + ": cannot create an lz4 context");
    std::size_t src_pos = 0, dst_pos = 0, hint = 1;
    while (hint != 0 && src_pos < packed.size()) {
      std::size_t src_n = packed.size() - src_pos, dst_n = out.size() - dst_pos;
      hint = LZ4F_decompress(ctx, out.data() + dst_pos, &dst_n, packed.data() + src_pos, &src_n,
                             nullptr);
      if (LZ4F_isError(hint)) {
        const std::string msg = LZ4F_getErrorName(hint);
        LZ4F_freeDecompressionContext(ctx);
        throw InputError(path_, where + ": lz4: " + msg);
      }
      src_pos += src_n;
      dst_pos += dst_n;
      if (src_n == 0 && dst_n == 0) break;
    }
    LZ4F_freeDecompressionContext(ctx);
    if (hint != 0 || dst_pos != out.size())
      throw InputError(path_, where + ": lz4 frame is cut off or its size does not match");
  } else {
    throw InputError(path_, where + ": unsupported compression '" + c.compression +
                                "' (tiro reads zstd, lz4 and uncompressed chunks)");
  }
  if (c.crc != 0) {
    const auto crc =
        static_cast<std::uint32_t>(crc32(0L, out.data(), static_cast<uInt>(out.size())));
    if (crc != c.crc)
      throw InputError(path_, where + ": CRC-32 of the records does not match (corrupt chunk)");
  }
  return out;
}

void McapReader::for_each_message(const Visitor& visit) {
  for (std::size_t i = 0; i < chunks_.size(); ++i) {
    const auto records = decompress(chunks_[i]);
    walk_records(records.data(), records.size(), chunks_[i].records_offset, true,
                 static_cast<std::int64_t>(i), &visit);
  }
  for (const auto& [offset, len] : loose_messages_) {
    const auto rec = read_at(offset, 9 + len);
    walk_records(rec.data(), rec.size(), offset, false, -1, &visit);
  }
}

std::vector<std::uint8_t> McapReader::read(const MessageRef& ref) const {
  if (ref.chunk < 0) return read_at(ref.offset, ref.size);
  std::shared_ptr<const std::vector<std::uint8_t>> records;
  {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    if (cached_chunk_ == ref.chunk) records = cached_records_;
  }
  if (!records) {
    records = std::make_shared<const std::vector<std::uint8_t>>(
        decompress(chunks_.at(static_cast<std::size_t>(ref.chunk))));
    std::lock_guard<std::mutex> lock(cache_mutex_);
    cached_chunk_ = ref.chunk;
    cached_records_ = records;
  }
  if (ref.offset > records->size() || ref.size > records->size() - ref.offset)
    throw InputError(path_, "MCAP message reference outside its chunk");
  return std::vector<std::uint8_t>(
      records->begin() + static_cast<std::ptrdiff_t>(ref.offset),
      records->begin() + static_cast<std::ptrdiff_t>(ref.offset + ref.size));
}

McapWriter::McapWriter(const std::string& path, Compression compression, std::size_t chunk_bytes)
    : path_(path), compression_(compression), chunk_bytes_(chunk_bytes) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_)
    throw InputError(path, std::string("cannot open for writing: ") + std::strerror(errno));
  std::vector<std::uint8_t> out(kMagic, kMagic + sizeof kMagic);
  std::vector<std::uint8_t> header;
  put_str(header, "ros2");
  put_str(header, "tiro");
  put_record(out, kHeader, header);
  put(out);
}

McapWriter::~McapWriter() {
  if (!file_) return;
  try {
    close();
  } catch (...) {
  }
}

void McapWriter::put(const std::vector<std::uint8_t>& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw InputError(path_, "write failed (disk full?)");
  offset_ += bytes.size();
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     const std::string& data) {
  std::vector<std::uint8_t> c;
  const std::uint16_t id = next_schema_++;
  put_le<std::uint16_t>(c, id);
  put_str(c, name);
  put_str(c, encoding);
  put_str(c, data);
  std::vector<std::uint8_t> rec;
  put_record(rec, kSchema, c);
  put(rec);
  summary_schemas_.insert(summary_schemas_.end(), rec.begin(), rec.end());
  return id;
}

std::uint16_t McapWriter::add_channel(const std::string& topic, std::uint16_t schema_id,
                                      const std::string& message_encoding) {
  std::vector<std::uint8_t> c;
  const std::uint16_t id = next_channel_++;
  put_le<std::uint16_t>(c, id);
  put_le<std::uint16_t>(c, schema_id);
  put_str(c, topic);
  put_str(c, message_encoding);
  put_le<std::uint32_t>(c, 0);  // metadata: an empty map
  std::vector<std::uint8_t> rec;
  put_record(rec, kChannel, c);
  put(rec);
  summary_channels_.insert(summary_channels_.end(), rec.begin(), rec.end());
  return id;
}

void McapWriter::write(std::uint16_t channel, std::uint64_t log_time_ns,
                       std::uint64_t publish_time_ns, const std::vector<std::uint8_t>& payload) {
  if (chunk_.empty()) chunk_start_ns_ = log_time_ns;
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  std::vector<std::uint8_t> c;
  c.reserve(22 + payload.size());
  put_le<std::uint16_t>(c, channel);
  put_le<std::uint32_t>(c, sequence_[channel]++);
  put_le<std::uint64_t>(c, log_time_ns);
  put_le<std::uint64_t>(c, publish_time_ns);
  c.insert(c.end(), payload.begin(), payload.end());
  put_record(chunk_, kMessage, c);
  if (chunk_.size() >= chunk_bytes_) flush_chunk();
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  std::vector<std::uint8_t> packed;
  std::string name;
  if (compression_ == Compression::kZstd) {
    name = "zstd";
    packed.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n =
        ZSTD_compress(packed.data(), packed.size(), chunk_.data(), chunk_.size(), 3);
    if (ZSTD_isError(n)) throw InputError(path_, std::string("zstd: ") + ZSTD_getErrorName(n));
    packed.resize(n);
  } else if (compression_ == Compression::kLz4) {
    name = "lz4";
    packed.resize(LZ4F_compressFrameBound(chunk_.size(), nullptr));
    const std::size_t n =
        LZ4F_compressFrame(packed.data(), packed.size(), chunk_.data(), chunk_.size(), nullptr);
    if (LZ4F_isError(n)) throw InputError(path_, std::string("lz4: ") + LZ4F_getErrorName(n));
    packed.resize(n);
  } else {
    packed = chunk_;
  }
  std::vector<std::uint8_t> c;
  put_le<std::uint64_t>(c, chunk_start_ns_);
  put_le<std::uint64_t>(c, chunk_end_ns_);
  put_le<std::uint64_t>(c, chunk_.size());
  put_le<std::uint32_t>(
      c, static_cast<std::uint32_t>(crc32(0L, chunk_.data(), static_cast<uInt>(chunk_.size()))));
  put_str(c, name);
  put_le<std::uint64_t>(c, packed.size());
  c.insert(c.end(), packed.begin(), packed.end());
  std::vector<std::uint8_t> rec;
  put_record(rec, kChunk, c);
  const std::uint64_t chunk_offset = offset_;
  put(rec);
  std::vector<std::uint8_t> idx;
  put_le<std::uint64_t>(idx, chunk_start_ns_);
  put_le<std::uint64_t>(idx, chunk_end_ns_);
  put_le<std::uint64_t>(idx, chunk_offset);
  put_le<std::uint64_t>(idx, rec.size());
  put_le<std::uint32_t>(idx, 0);  // message_index_offsets: none written
  put_le<std::uint64_t>(idx, 0);  // message_index_length
  put_str(idx, name);
  put_le<std::uint64_t>(idx, packed.size());
  put_le<std::uint64_t>(idx, chunk_.size());
  put_record(chunk_indexes_, kChunkIndex, idx);
  chunk_.clear();
  chunk_end_ns_ = 0;
}

void McapWriter::close() {
  if (!file_) return;
  flush_chunk();
  std::vector<std::uint8_t> out;
  std::vector<std::uint8_t> data_end;
  put_le<std::uint32_t>(data_end, 0);  // data section CRC not computed
  put_record(out, kDataEnd, data_end);
  const std::uint64_t summary_start = offset_ + out.size();
  out.insert(out.end(), summary_schemas_.begin(), summary_schemas_.end());
  out.insert(out.end(), summary_channels_.begin(), summary_channels_.end());
  out.insert(out.end(), chunk_indexes_.begin(), chunk_indexes_.end());
  std::vector<std::uint8_t> footer;
  put_le<std::uint64_t>(footer, summary_start);
  put_le<std::uint64_t>(footer, 0);  // no summary offset section
  put_le<std::uint32_t>(footer, 0);  // summary CRC not computed
  put_record(out, kFooter, footer);
  out.insert(out.end(), kMagic, kMagic + sizeof kMagic);
  put(out);
  const bool ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok) throw InputError(path_, "close failed (disk full?)");
}

}  // namespace tiro::io
