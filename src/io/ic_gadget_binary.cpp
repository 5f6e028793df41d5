// ICFormat 1 and 2: GADGET-2's binary snapshot format (its io.c and read_ic.c), as N-GenIC,
// MUSIC and GADGET-2 write it. A file is a sequence of Fortran records, each framed by its
// length in bytes (int32) before and after: the 256-byte header, then one block per
// quantity with the particles in type order. Format 2 puts a record of a 4-character
// block name and an int32 before every block, so blocks are found by name; format 1 has
// them in GADGET-2's order, each present only when it holds any particle.
#include <algorithm>
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

#include "ic_format.hpp"
#include "virial/core/errors.hpp"
#include "virial/core/log.hpp"

namespace virial {
namespace fs = std::filesystem;

namespace {

constexpr std::uint32_t kHeaderBytes = 256;
constexpr std::uint32_t kNameRecordBytes = 8;  // format 2: 4 characters and an int32

// Which particles a block holds, in type order.
enum class BlockTypes { All, WithoutMassTable, Gas };

struct BlockKind {
  const char* name;   // format 2's block name
  const char* field;  // the store field it fills; nullptr: read past
  BlockTypes types;
};

// GADGET-2's order of the blocks an IC file may hold (format 1 depends on it).
constexpr BlockKind kBlockKinds[] = {
    {"POS ", "Coordinates", BlockTypes::All},      {"VEL ", "Velocities", BlockTypes::All},
    {"ID  ", "ParticleIDs", BlockTypes::All},      {"MASS", "Masses", BlockTypes::WithoutMassTable},
    {"U   ", "InternalEnergy", BlockTypes::Gas},   {"RHO ", nullptr, BlockTypes::Gas},
    {"HSML", "SmoothingLength", BlockTypes::Gas},
};

// The kind of block whose member `key` (name or field) equals value, or nullptr.
const BlockKind* block_kind(const char* BlockKind::*key, const std::string& value) {
  for (const BlockKind& kind : kBlockKinds)
    if (kind.*key && value == kind.*key) return &kind;
  return nullptr;
}

std::string trimmed(const std::string& block_name) {
  return block_name.substr(0, block_name.find_last_not_of(' ') + 1);
}

template <class T>
T byte_swapped(T value) {
  auto bytes = std::bit_cast<std::array<std::byte, sizeof(T)>>(value);
  std::reverse(bytes.begin(), bytes.end());
  return std::bit_cast<T>(bytes);
}

// A value of type T at p, in a file of the machine's byte order or (swapped) the other.
template <class T>
T stored_value(const std::byte* p, bool swapped) {
  T value;
  std::memcpy(&value, p, sizeof value);
  return swapped ? byte_swapped(value) : value;
}

// GADGET-2's io_header, the fields virial uses.
struct Header {
  std::array<std::int32_t, kParticleTypes> npart{};
  std::array<double, kParticleTypes> mass{};
  double time = 0, box_size = 0;
  std::array<std::uint32_t, kParticleTypes> npart_total{}, npart_total_high_word{};
  std::int32_t num_files = 1, flag_entropy_instead_u = 0;
};

// One record's payload: where it starts in the file and how many bytes it holds.
struct Record {
  std::string name;  // format 2's block name; format 1: assigned from the order
  std::uint64_t offset = 0, bytes = 0;
};

// A file opened for reading in either byte order (that of its first record marker).
class BinaryFile {
 public:
  BinaryFile(const std::string& path, IcFormat ic_format) : path_(path), format_(ic_format) {
    if (!fs::exists(path)) throw InputError(path + ": file not found");
    size_ = fs::file_size(path);
    in_.open(path, std::ios::binary);
    if (!in_) throw InputError(path + ": cannot be opened for reading");
    const std::uint32_t expected = ic_format == IcFormat::GadgetBinary ? kHeaderBytes : kNameRecordBytes;
    const std::uint32_t marker = read_value<std::uint32_t>(0);
    if (marker == expected) return;
    swapped_ = true;
    if (byte_swapped(marker) == expected) return;
    throw InputError(path + ": " + not_this_format(marker));
  }

  // Every record, its framing checked: a truncated file or markers that disagree throw.
  std::vector<Record> records() {
    std::vector<Record> out;
    std::uint64_t at = 0;
    while (at < size_) {
      Record record;
      if (format_ == IcFormat::GadgetBinaryNamed) {
        Record name = framed_record(at, "a block name record");
        if (name.bytes != kNameRecordBytes)
          throw InputError(path_ + format(": the block name record at byte %llu holds %llu bytes, not 8; the file "
                                          "is corrupt or not GADGET format 2",
                                          static_cast<unsigned long long>(at),
                                          static_cast<unsigned long long>(name.bytes)));
        char label[5] = {};
        read(name.offset, 4, label);
        record.name = label;
        at = name.offset + name.bytes + 4;
      }
      // Format 1's blocks have names only after the header is read: they are numbered here.
      Record data = framed_record(at, record.name.empty() ? "record " + std::to_string(out.size() + 1)
                                                          : "block " + trimmed(record.name));
      record.offset = data.offset;
      record.bytes = data.bytes;
      at = data.offset + data.bytes + 4;
      out.push_back(record);
    }
    return out;
  }

  Header header(const Record& head) {
    if (head.bytes != kHeaderBytes || (format_ == IcFormat::GadgetBinaryNamed && head.name != "HEAD"))
      throw InputError(path_ + ": the first block is not the 256-byte header (HEAD); not a GADGET binary IC file");
    Header h;
    const std::uint64_t at = head.offset;
    for (int t = 0; t < kParticleTypes; ++t) {
      h.npart[t] = read_value<std::int32_t>(at + 4 * t);
      h.mass[t] = read_value<double>(at + 24 + 8 * t);
      h.npart_total[t] = read_value<std::uint32_t>(at + 96 + 4 * t);
      h.npart_total_high_word[t] = read_value<std::uint32_t>(at + 168 + 4 * t);
      if (h.npart[t] < 0)
        throw InputError(path_ + format(": the header's npart[%d] is %d; the file is corrupt", t, h.npart[t]));
    }
    h.time = read_value<double>(at + 72);
    h.num_files = read_value<std::int32_t>(at + 124);
    h.box_size = read_value<double>(at + 128);
    h.flag_entropy_instead_u = read_value<std::int32_t>(at + 192);
    return h;
  }

  // `bytes` bytes from `at` into out, in the file's byte order.
  void read(std::uint64_t at, std::uint64_t bytes, void* out) {
    if (at + bytes > size_) throw InputError(path_ + truncated_at(at + bytes));
    in_.seekg(static_cast<std::streamoff>(at));
    in_.read(static_cast<char*>(out), static_cast<std::streamsize>(bytes));
    if (!in_)
      throw InputError(path_ + ": cannot read " + std::to_string(bytes) + " bytes at byte " + std::to_string(at));
  }

  template <class T>
  T read_value(std::uint64_t at) {
    std::array<std::byte, sizeof(T)> bytes;
    read(at, sizeof(T), bytes.data());
    return stored_value<T>(bytes.data(), swapped_);
  }

  bool swapped() const { return swapped_; }

 private:
  // A record at `at`: its payload, after checking that the markers around it agree.
  Record framed_record(std::uint64_t at, const std::string& what) {
    const std::uint64_t bytes = read_value<std::uint32_t>(at);
    const std::uint64_t end = at + 4 + bytes;
    if (end + 4 > size_)
      throw InputError(path_ + ": " + what + " at byte " + std::to_string(at) + " says it holds " +
                       std::to_string(bytes) + " bytes, but the file ends at byte " + std::to_string(size_) +
                       "; the file is truncated (copy it again) or corrupt");
    const std::uint64_t trailer = read_value<std::uint32_t>(end);
    if (trailer != bytes)
      throw InputError(path_ + ": the record markers of " + what + " at byte " + std::to_string(at) + " disagree (" +
                       std::to_string(bytes) + " before, " + std::to_string(trailer) +
                       " after); the file is corrupt or not in GADGET format " +
                       std::to_string(static_cast<int>(format_)));
    return {"", at + 4, bytes};
  }

  std::string truncated_at(std::uint64_t needed) const {
    return ": the file ends at byte " + std::to_string(size_) + ", before byte " + std::to_string(needed) +
           "; it is truncated (copy it again)";
  }

  // Why the first marker does not open this format, with the likely right ICFormat.
  std::string not_this_format(std::uint32_t marker) {
    char signature[4] = {};
    if (size_ >= 4) read(0, 4, signature);
    if (std::memcmp(signature, "\x89HDF", 4) == 0) return "an HDF5 file; set ICFormat 3";
    const std::uint32_t other = format_ == IcFormat::GadgetBinary ? kNameRecordBytes : kHeaderBytes;
    if (marker == other || byte_swapped(marker) == other)
      return format("this looks like GADGET format %d (named blocks %s); set ICFormat %d",
                    format_ == IcFormat::GadgetBinary ? 2 : 1, format_ == IcFormat::GadgetBinary ? "present" : "absent",
                    format_ == IcFormat::GadgetBinary ? 2 : 1);
    return format("the first record marker is %u, not %u in either byte order; not a GADGET format %d file "
                  "(set ICFormat to the file's format: 1 or 2 GADGET binary, 3 HDF5)",
                  marker, format_ == IcFormat::GadgetBinary ? kHeaderBytes : kNameRecordBytes,
                  static_cast<int>(format_));
  }

  std::string path_;
  IcFormat format_;
  std::uint64_t size_ = 0;
  std::ifstream in_;
  bool swapped_ = false;
};

// Where one store field's values are in a file.
struct FieldBlock {
  std::uint64_t offset = 0;  // the block's first byte
  int width = 8;              // bytes per component: 4 (float32, uint32) or 8 (float64, uint64)
  std::array<std::uint64_t, kParticleTypes> rows{}, rows_before{};  // per type; of the earlier types
};

struct FileLayout {
  bool swapped = false;
  std::map<std::string, FieldBlock> fields;  // by store field name
};

class GadgetBinaryFormat final : public InitialConditionsFormat {
 public:
  explicit GadgetBinaryFormat(IcFormat ic_format) : format_(ic_format) {}
  std::vector<std::string> resolve(const std::string& init_cond_file) const override;
  void inspect(InitialConditionsInfo& info, const ParticleStore& store) override;
  void read_rows(const InitialConditionsInfo& info, std::size_t file, int type, const FieldInfo& field,
                 std::uint64_t first, std::uint64_t count, std::byte* target) const override;

 private:
  FileLayout inspect_file(const std::string& path, bool first, InitialConditionsInfo& info,
                          const ParticleStore& store) const;
  IcFormat format_;
  std::vector<FileLayout> layouts_;  // per file of the set
};

std::vector<std::string> GadgetBinaryFormat::resolve(const std::string& init_cond_file) const {
  const std::string first = init_cond_file + ".0";
  // As GADGET-2 and -4 (find_files): a set NAME.0 ... comes before a single file NAME.
  if (!fs::exists(first)) {
    if (fs::exists(init_cond_file)) return {init_cond_file};
    throw InputError("InitCondFile '" + init_cond_file + "': neither " + first + " nor " + init_cond_file +
                     " exists; check the path (GADGET binary ICs are named as given, a set as NAME.0 ... NAME.K)");
  }
  BinaryFile file(first, format_);
  const std::int32_t files = file.header(file.records().at(0)).num_files;
  if (files < 1) throw InputError(first + ": the header's num_files is " + std::to_string(files) + ", must be >= 1");
  std::vector<std::string> names;
  for (int k = 0; k < files; ++k) names.push_back(init_cond_file + "." + std::to_string(k));
  return names;
}

void GadgetBinaryFormat::inspect(InitialConditionsInfo& info, const ParticleStore& store) {
  layouts_.clear();
  for (std::size_t f = 0; f < info.files.size(); ++f)
    layouts_.push_back(inspect_file(info.files[f], f == 0, info, store));
}

FileLayout GadgetBinaryFormat::inspect_file(const std::string& path, bool first, InitialConditionsInfo& info,
                                            const ParticleStore& store) const {
  BinaryFile file(path, format_);
  std::vector<Record> records = file.records();
  const Header h = file.header(records.at(0));
  if (first) {
    for (int t = 0; t < kParticleTypes; ++t)
      info.total[t] = h.npart_total[t] + (std::uint64_t{h.npart_total_high_word[t]} << 32);
    info.mass_table = h.mass;
    info.time = h.time;
    info.box_size = {h.box_size};
    info.flag_entropy = h.flag_entropy_instead_u;
  }
  std::array<std::uint64_t, kParticleTypes> this_file{};
  for (int t = 0; t < kParticleTypes; ++t) this_file[t] = static_cast<std::uint64_t>(h.npart[t]);
  info.per_file.push_back(this_file);

  // Rows of each type a block kind holds in this file (its own MassTable decides MASS).
  auto rows_of = [&](BlockTypes types, int t) -> std::uint64_t {
    if (types == BlockTypes::Gas && t != 0) return 0;
    if (types == BlockTypes::WithoutMassTable && h.mass[t] != 0) return 0;
    return this_file[t];
  };
  auto block_rows = [&](BlockTypes types) {
    std::uint64_t n = 0;
    for (int t = 0; t < kParticleTypes; ++t) n += rows_of(types, t);
    return n;
  };
  // Format 1: the blocks in GADGET-2's order, those with particles; records after them
  // (a snapshot's POT, ACCE, ...) are read past.
  if (format_ == IcFormat::GadgetBinary) {
    std::size_t next = 1;
    for (const BlockKind& kind : kBlockKinds)
      if (block_rows(kind.types) > 0 && next < records.size()) records[next++].name = kind.name;
  }

  FileLayout layout;
  layout.swapped = file.swapped();
  std::string counts;
  for (int t = 0; t < kParticleTypes; ++t) counts += (t ? " " : "") + std::to_string(this_file[t]);
  for (std::size_t r = 1; r < records.size(); ++r) {
    const Record& record = records[r];
    const BlockKind* kind = block_kind(&BlockKind::name, record.name);
    if (!kind || !kind->field || !store.find(kind->field)) continue;  // unknown or unused: skipped
    if (layout.fields.count(kind->field))
      throw InputError(path + ": block " + trimmed(kind->name) + " occurs twice; the file is corrupt");
    const int columns = components(store.info(*store.find(kind->field)).type);
    const std::uint64_t rows = block_rows(kind->types);
    const std::uint64_t values = rows * static_cast<std::uint64_t>(columns);
    const bool width_ok = values > 0 && (record.bytes == 4 * values || record.bytes == 8 * values);
    if (!width_ok)
      throw InputError(path + format(": block %s holds %llu bytes, not %d x 4 or %d x 8 bytes for each of the %llu "
                                     "particles the header counts for it (npart = %s); the file does not match its "
                                     "header (truncated when written, or not in GADGET format %d)",
                                     trimmed(kind->name).c_str(), static_cast<unsigned long long>(record.bytes),
                                     columns, columns, static_cast<unsigned long long>(rows), counts.c_str(),
                                     static_cast<int>(format_)));
    FieldBlock block;
    block.offset = record.offset;
    block.width = static_cast<int>(record.bytes / values);
    std::uint64_t before = 0;
    for (int t = 0; t < kParticleTypes; ++t) {
      block.rows[t] = rows_of(kind->types, t);
      block.rows_before[t] = before;
      before += block.rows[t];
    }
    layout.fields[kind->field] = block;
  }

  for (int t = 0; t < kParticleTypes; ++t) {
    if (this_file[t] == 0) continue;
    std::vector<std::string> present;
    for (int f = 0; f < store.field_count(); ++f) {
      const FieldInfo& field = store.info(f);
      if (!field_applies(field, t)) continue;
      if (auto block = layout.fields.find(field.name); block != layout.fields.end() && block->second.rows[t] > 0) {
        present.push_back(field.name);
        continue;
      }
      if (!required_in_ics(field, t, info)) continue;
      const BlockKind* kind = block_kind(&BlockKind::field, field.name);
      if (!kind)
        throw InputError(path + ": GADGET binary ICs have no block for " + field.name +
                         ", which this run needs; write the ICs as HDF5 (ICFormat 3)");
      throw InputError(path + ": the header counts " + std::to_string(this_file[t]) + " particles of type " +
                       std::to_string(t) + " but the file has no block " + trimmed(kind->name) + " (" + field.name +
                       ")" + (field.name == "Masses" ? " and MassTable[" + std::to_string(t) + "] is 0" : "") +
                       "; the file is incomplete");
    }
    if (info.datasets[t].empty()) info.datasets[t] = present;
  }
  return layout;
}

void GadgetBinaryFormat::read_rows(const InitialConditionsInfo& info, std::size_t file_index, int type,
                                   const FieldInfo& field, std::uint64_t first, std::uint64_t count,
                                   std::byte* target) const {
  const FileLayout& layout = layouts_.at(file_index);
  auto found = layout.fields.find(field.name);
  if (found == layout.fields.end() || found->second.rows[type] == 0) return;  // e.g. MASS of a MassTable type
  const FieldBlock& block = found->second;
  const std::uint64_t values = count * static_cast<std::uint64_t>(components(field.type));
  std::vector<std::byte> raw(values * static_cast<std::uint64_t>(block.width));
  BinaryFile file(info.files[file_index], format_);
  file.read(block.offset + (block.rows_before[type] + first) * components(field.type) * block.width, raw.size(),
            raw.data());
  // Converts the file's values (either byte order, 4 or 8 bytes) to the store's.
  auto convert = [&]<class Narrow, class Wide, class Out>(Out* out) {
    for (std::uint64_t k = 0; k < values; ++k) {
      const std::byte* p = raw.data() + k * static_cast<std::uint64_t>(block.width);
      const Out value = block.width == 4 ? static_cast<Out>(stored_value<Narrow>(p, layout.swapped))
                                         : static_cast<Out>(stored_value<Wide>(p, layout.swapped));
      std::memcpy(out + k, &value, sizeof value);
    }
  };
  switch (field.type) {
    case FieldType::Float64:
    case FieldType::Vec3: convert.operator()<float, double>(reinterpret_cast<double*>(target)); break;
    case FieldType::UInt64:
      convert.operator()<std::uint32_t, std::uint64_t>(reinterpret_cast<std::uint64_t*>(target));
      break;
    default: throw std::logic_error("GADGET binary ICs: no conversion to the type of field " + field.name);
  }
}

}  // namespace

std::unique_ptr<InitialConditionsFormat> make_gadget_binary_ic_format(IcFormat ic_format) {
  return std::make_unique<GadgetBinaryFormat>(ic_format);
}

}  // namespace virial
