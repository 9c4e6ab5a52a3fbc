#include "c3d_parameter_section.h"

#include <algorithm>
#include <map>
#include <set>
#include <cstdlib>
#include <string>

namespace opticap::io::internal {
namespace {

struct ParameterRecord {
  int group_id = 0;
  C3dParameter parameter;
};

bool IsKnownType(int type) { return type == -1 || type == 1 || type == 2 || type == 4; }

std::string Describe(std::uint64_t file_position) {
  return "parameter record at byte " + std::to_string(file_position);
}

}  // namespace

C3dParameterSection ParseC3dParameterSection(const C3dBytes& section, std::size_t record_bound,
                                             std::vector<C3dWarning>& warnings) {
  C3dParameterSection result;
  section.Require(0, 4, "parameter section start");
  result.declared_block_count = section.U8(2, "parameter section start");
  record_bound = std::min(record_bound, section.size());

  std::vector<ParameterRecord> records;
  std::size_t position = 4;
  std::size_t records_end = 4;  // one past the last byte of the last record read
  bool terminated = false;
  while (position < record_bound) {
    const std::uint64_t at = section.file_offset() + position;
    const std::string what = Describe(at);
    if (!section.Has(position, 2)) break;
    const int name_length = section.I8(position, what);
    const int group_id = section.I8(position + 1, what);
    if (name_length == 0 || group_id == 0) {
      terminated = true;
      break;
    }
    const std::size_t name_size = static_cast<std::size_t>(std::abs(name_length));
    // Names are case-insensitive; the C3D documentation writes them in upper
    // case, and some writers do not: they are kept upper case.
    std::string name = section.Text(position + 2, name_size, what + " (name)");
    for (char& c : name) {
      if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
    }
    const std::size_t offset_position = position + 2 + name_size;
    const int next_offset = section.I16(offset_position, what + " (offset of the next record)");
    std::size_t cursor = offset_position + 2;
    const bool locked = name_length < 0;

    if (group_id < 0) {
      C3dGroup group;
      group.id = -group_id;
      group.name = std::move(name);
      group.locked = locked;
      const std::size_t description_size = section.U8(cursor, what + " (description length)");
      group.description = section.Text(cursor + 1, description_size, what + " (description)");
      cursor += 1 + description_size;
      result.groups.push_back(std::move(group));
    } else {
      ParameterRecord record;
      record.group_id = group_id;
      C3dParameter& parameter = record.parameter;
      parameter.name = std::move(name);
      parameter.locked = locked;
      const int type = section.I8(cursor, what + " (type)");
      if (!IsKnownType(type)) {
        section.Fail(what + " (" + C3dPrintable(parameter.name) + ") has unknown type " +
                     std::to_string(type) + " (C3D knows -1, 1, 2 and 4)");
      }
      parameter.type = static_cast<C3dParameterType>(type);
      const std::size_t dimension_count = section.U8(cursor + 1, what + " (dimension count)");
      cursor += 2;
      section.Require(cursor, dimension_count, what + " (dimensions)");
      // The element count is bounded by what the section holds before it is
      // multiplied further, so it cannot overflow.
      const std::size_t element_size = static_cast<std::size_t>(std::abs(type));
      const std::size_t room = section.size() - cursor - dimension_count;
      std::size_t element_count = 1;
      for (std::size_t d = 0; d < dimension_count; ++d) {
        const int dimension = section.U8(cursor + d, what);
        parameter.dimensions.push_back(dimension);
        element_count *= static_cast<std::size_t>(dimension);
        if (element_count * element_size > room) {
          section.Fail(what + " (" + C3dPrintable(parameter.name) + "): its dimensions need more bytes than " +
                       "the file holds after it");
        }
      }
      cursor += dimension_count;
      const std::size_t data_size = element_count * element_size;
      section.Require(cursor, data_size, what + " (" + C3dPrintable(parameter.name) + " data)");
      switch (parameter.type) {
        case C3dParameterType::kChar:
          parameter.chars = section.Text(cursor, data_size, what);
          break;
        case C3dParameterType::kByte:
          parameter.numbers.reserve(element_count);
          for (std::size_t i = 0; i < element_count; ++i) {
            parameter.numbers.push_back(section.U8(cursor + i, what));
          }
          break;
        case C3dParameterType::kInt16:
          parameter.numbers.reserve(element_count);
          for (std::size_t i = 0; i < element_count; ++i) {
            parameter.numbers.push_back(section.I16(cursor + 2 * i, what));
          }
          break;
        case C3dParameterType::kFloat:
          parameter.numbers.reserve(element_count);
          for (std::size_t i = 0; i < element_count; ++i) {
            parameter.numbers.push_back(section.F32(cursor + 4 * i, what));
          }
          break;
      }
      cursor += data_size;
      const std::size_t description_size = section.U8(cursor, what + " (description length)");
      parameter.description = section.Text(cursor + 1, description_size, what + " (description)");
      cursor += 1 + description_size;
      records.push_back(std::move(record));
    }
    records_end = std::max(records_end, cursor);

    if (next_offset == 0) {
      terminated = true;
      break;
    }
    if (next_offset < 0) {
      warnings.push_back({what + " has a negative offset to the next record (" +
                          std::to_string(next_offset) +
                          "); the parameter section was taken to end with it"});
      terminated = true;
      break;
    }
    position = offset_position + static_cast<std::size_t>(next_offset);
  }

  const std::size_t declared_end =
      static_cast<std::size_t>(result.declared_block_count) * 512;
  if (declared_end > 0 && records_end > declared_end) {
    warnings.push_back({"parameter records continue past the " +
                        std::to_string(result.declared_block_count) +
                        " block(s) the parameter section declares (last record ends at byte " +
                        std::to_string(section.file_offset() + records_end) +
                        "); all were read"});
  }
  if (!terminated) {
    if (position > section.size()) {
      warnings.push_back({"the last parameter record points past " +
                          std::string(section.end_name()) + " (to byte " +
                          std::to_string(section.file_offset() + position) +
                          ") for the next one; the section was taken to end with it"});
    } else if (position >= record_bound && position < section.size()) {
      warnings.push_back({"parameter records run up to the data start at byte " +
                          std::to_string(section.file_offset() + record_bound) +
                          " without a closing record; what follows was taken for data"});
    } else {
      warnings.push_back({"parameter section ends with the file, without a closing record"});
    }
  }

  // Parameters join their group (the first with their id); those of a group
  // without a record get a group of their own named "#<id>", after the
  // others. Each odd case is reported once.
  std::map<int, std::size_t> group_of_id;
  std::map<std::string, int> id_of_name;
  std::set<int> shared_ids;
  std::set<std::string> shared_names;
  for (std::size_t i = 0; i < result.groups.size(); ++i) {
    const C3dGroup& group = result.groups[i];
    if (!group_of_id.emplace(group.id, i).second && shared_ids.insert(group.id).second) {
      warnings.push_back({"several groups have the id " + std::to_string(group.id) +
                          "; its parameters were given to the first, " +
                          C3dPrintable(result.groups[group_of_id[group.id]].name)});
    }
    if (!id_of_name.emplace(group.name, group.id).second && shared_names.insert(group.name).second) {
      warnings.push_back({"several groups are named " + C3dPrintable(group.name) +
                          "; parameters are looked up in each"});
    }
  }
  for (ParameterRecord& record : records) {
    auto found = group_of_id.find(record.group_id);
    if (found == group_of_id.end()) {
      C3dGroup made_up;
      made_up.id = record.group_id;
      made_up.name = std::to_string(record.group_id);
      made_up.name.insert(made_up.name.begin(), '#');
      warnings.push_back({"parameters name group id " + std::to_string(record.group_id) +
                          ", which has no group record; they were kept in a group named " +
                          made_up.name});
      result.groups.push_back(std::move(made_up));
      found = group_of_id.emplace(record.group_id, result.groups.size() - 1).first;
    }
    result.groups[found->second].parameters.push_back(std::move(record.parameter));
  }
  return result;
}

}  // namespace opticap::io::internal
