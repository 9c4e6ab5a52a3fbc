#pragma once
// Decoding of the C3D header, the file's first 512-byte block (internal to io).
//
// The header is 256 16-bit words in the file's number format; word n
// (1-based, as the C3D documentation counts) starts at byte 2 (n - 1):
//   word 1        byte 0: block number of the parameter section (1-based);
//                 byte 1: 0x50, the C3D key
//   word 2        number of 3D points per frame
//   word 3        analog samples per frame, all channels together
//   word 4        first frame number (unsigned)
//   word 5        last frame number (unsigned)
//   word 6        maximum interpolation gap, in frames
//   words 7-8     POINT:SCALE as a float (negative: float storage)
//   word 9        block number where the data starts (1-based, unsigned)
//   word 10       analog samples per channel per point frame
//   words 11-12   point frame rate (Hz) as a float
//   word 148      0x3039 when a label and range section exists
//   word 149      its first block
//   word 150      0x3039 when event labels are 4 characters long
//   word 151      number of header events (at most 18)
//   words 153-188 18 event times in seconds, floats
//   words 189-197 18 event display flags, one byte each (0 = off)
//   words 199-234 18 event labels, 4 characters each

#include <cstdint>
#include <vector>

#include "c3d_bytes.h"
#include "opticap/io/c3d_file.h"

namespace opticap::io::internal {

inline constexpr std::size_t kC3dBlockBytes = 512;
inline constexpr std::uint8_t kC3dKeyByte = 0x50;
inline constexpr std::uint16_t kC3dHeaderKeyWord = 0x3039;  // 12345
inline constexpr int kC3dMaxHeaderEvents = 18;

// `block` holds at least the first 512 bytes of the file.
C3dHeader DecodeC3dHeader(const C3dBytes& block, std::vector<C3dWarning>& warnings);

}  // namespace opticap::io::internal
