#pragma once
// Parsing of the C3D parameter section (internal to io).
//
// The section starts at the block the header's first byte names. Its first
// four bytes: [0] first parameter block (often 1, sometimes 0; ignored),
// [1] 0x50 key (ignored: some writers store 0), [2] number of 512-byte blocks
// of the section, [3] processor type (83 + n, see c3d_byte_order.h).
// Records follow from byte 4, each:
//   int8   name length; negative: the record is locked
//   int8   group id; negative: a group record (id = -value); positive: a
//          parameter of the group with that id; 0 ends the section
//   char   name[|length|]
//   int16  offset from this int16 to the next record; 0: last record
// then, for a group:
//   uint8  description length, char description[...]
// and for a parameter:
//   int8   type: -1 char, 1 byte, 2 int16, 4 float (|type| bytes per element)
//   uint8  number of dimensions (0: a scalar)
//   uint8  dimensions[n], the first varying fastest
//   data   product(dimensions) * |type| bytes
//   uint8  description length, char description[...]
// A name length of 0 also ends the section. Names are case-insensitive; the
// parser stores them in upper case.
//
// Real files break the rules in known ways: records continue past the
// declared block count, or the declared blocks reach into the data (records
// are then read as long as they start before the data), and parameters name
// groups that have no record. The parser recovers and says so in warnings.

#include <cstddef>
#include <vector>

#include "c3d_bytes.h"
#include "opticap/io/c3d_file.h"

namespace opticap::io::internal {

struct C3dParameterSection {
  int declared_block_count = 0;
  std::vector<C3dGroup> groups;  // file order; groups made up for orphan parameters last
};

// `section` holds the file from the section's first byte on (as far as it
// was read). Records are read while they start before `record_bound` (a
// position in `section`: the data start, or the end of what was read).
C3dParameterSection ParseC3dParameterSection(const C3dBytes& section, std::size_t record_bound,
                                             std::vector<C3dWarning>& warnings);

}  // namespace opticap::io::internal
