// MCAP (https://mcap.dev/spec), the container of ROS 2 bags since Iron: a reader and a writer for
// what tiro needs. No Debian package carries an MCAP library, so this is written here, small:
//   - records: Header, Footer, Schema, Channel, Message, Chunk, ChunkIndex, DataEnd; the others
//     (MessageIndex, Attachment, Metadata, Statistics, ...) are skipped by their length prefix;
//   - chunks compressed with zstd or lz4 (LZ4 frame format) or not at all, their CRC-32 checked;
//   - with a summary section, the chunks are found through its ChunkIndex records; without one
//     (a bag whose recorder died, or a writer that writes none), by a linear scan.
// Every length is checked against what is left, so a truncated or corrupt file gives an
// InputError naming the file and the byte offset, never a read past the end.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace tiro::io {

class McapReader {
 public:
  struct Channel {
    std::uint16_t id = 0;
    std::string topic, message_encoding, schema_name;
  };
  /// Where a message's bytes are: in chunk `chunk` (an index into the reader's chunk list) at
  /// `offset` of its decompressed records, or at file `offset` when chunk < 0.
  struct MessageRef {
    std::uint16_t channel = 0;
    std::uint64_t log_time_ns = 0;
    std::int64_t chunk = -1;
    std::uint64_t offset = 0, size = 0;
  };
  using Visitor =
      std::function<void(const MessageRef&, const std::uint8_t* data, std::size_t size)>;

  /// Opens the file, checks both magics (the trailing one only if the file seems complete), and
  /// reads every Schema and Channel. Throws InputError on anything malformed.
  explicit McapReader(const std::string& path);
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  const std::string& path() const { return path_; }
  const std::map<std::uint16_t, Channel>& channels() const { return channels_; }
  /// Calls `visit` for every message, in file order (chunks decompressed one at a time).
  void for_each_message(const Visitor& visit);
  /// The bytes of one message seen by for_each_message. Thread-safe (one decompressed chunk is
  /// cached, so consecutive messages of a chunk cost one decompression).
  std::vector<std::uint8_t> read(const MessageRef& ref) const;

 private:
  struct ChunkLocation {
    std::uint64_t records_offset = 0;  ///< file offset of the (compressed) records
    std::uint64_t compressed_size = 0, uncompressed_size = 0;
    std::uint32_t crc = 0;
    std::string compression;
  };
  std::vector<std::uint8_t> read_at(std::uint64_t offset, std::uint64_t size) const;
  std::vector<std::uint8_t> decompress(const ChunkLocation& c) const;
  void add_chunk_at(std::uint64_t record_offset, std::uint64_t content_len);
  void walk_records(const std::uint8_t* data, std::size_t size, std::uint64_t base, bool in_chunk,
                    std::int64_t chunk, const Visitor* visit);
  bool read_summary();
  void linear_scan();

  std::string path_;
  int fd_ = -1;
  std::uint64_t file_size_ = 0;
  std::map<std::uint16_t, std::string> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::vector<ChunkLocation> chunks_;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> loose_messages_;  ///< (offset, length)
  mutable std::mutex cache_mutex_;
  mutable std::int64_t cached_chunk_ = -1;
  mutable std::shared_ptr<const std::vector<std::uint8_t>> cached_records_;
};

class McapWriter {
 public:
  enum class Compression { kNone, kZstd, kLz4 };
  /// `chunk_bytes`: a chunk is closed once its records reach this size.
  McapWriter(const std::string& path, Compression compression = Compression::kZstd,
             std::size_t chunk_bytes = 4u << 20);
  ~McapWriter();  ///< closes the file if close() was not called (errors are then lost)
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;
  std::uint16_t add_schema(const std::string& name, const std::string& encoding,
                           const std::string& data);
  std::uint16_t add_channel(const std::string& topic, std::uint16_t schema_id,
                            const std::string& message_encoding);
  void write(std::uint16_t channel, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
             const std::vector<std::uint8_t>& payload);
  /// Flushes the open chunk and writes DataEnd, the summary (schemas, channels, chunk indexes)
  /// and the footer. Throws InputError if the disk write fails.
  void close();

 private:
  void flush_chunk();
  void put(const std::vector<std::uint8_t>& bytes);
  std::string path_;
  std::FILE* file_ = nullptr;
  Compression compression_;
  std::size_t chunk_bytes_;
  std::uint64_t offset_ = 0;
  std::vector<std::uint8_t> chunk_, summary_schemas_, summary_channels_, chunk_indexes_;
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::uint16_t next_schema_ = 1, next_channel_ = 0;
  std::map<std::uint16_t, std::uint32_t> sequence_;
};

}  // namespace tiro::io
