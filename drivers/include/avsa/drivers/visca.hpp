#pragma once
// The Sony VISCA protocol of the PTZ cameras (docs/hardware.md): packets for pan-tilt absolute
// position, zoom direct and the position inquiries, the replies (acknowledge, completion, error,
// inquiry data), and the one place where VISCA units become degrees and zoom factors.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace avsa::drivers::visca {

using Packet = std::vector<std::uint8_t>;

// --- units (Sony's table for the EVI-D70 / FCB PTZ heads: 0x0510 is 90 degrees) ---
inline constexpr double kUnitsPerDegree = 14.4;
inline constexpr int kZoomWideUnits = 0x0000;
inline constexpr int kZoomTeleUnits = 0x4000;  ///< the lens's longest focal length

/// Degrees (positive: pan right / tilt up, as VISCA counts) to signed VISCA units, rounded.
int degreesToUnits(double degrees);
double unitsToDegrees(int units);
/// Zoom factor 1 (wide) .. zoom_max (the camera model's tele) to zoom units, linear in between
/// (a real lens is not; the table of the camera at hand replaces this where it matters).
int zoomToUnits(double factor, double zoom_max);
double unitsToZoom(int units, double zoom_max);

// --- commands (address 1..7) ---
/// 8x 01 06 02 VV WW 0Y 0Y 0Y 0Y 0Z 0Z 0Z 0Z FF; speeds 0x01..0x18 (pan), 0x01..0x17 (tilt).
Packet panTiltAbsolute(int address, int pan_speed, int tilt_speed, int pan_units, int tilt_units);
/// 8x 01 04 47 0p 0q 0r 0s FF
Packet zoomDirect(int address, int zoom_units);
/// 8x 09 06 12 FF
Packet panTiltPositionInquiry(int address);
/// 8x 09 04 47 FF
Packet zoomPositionInquiry(int address);

/// Appends a 16-bit value as the four nibbles 0p 0q 0r 0s (two's complement when negative).
void appendNibbles(Packet& p, int value);

// --- replies ---
struct Reply {
  enum class Kind { kAck, kCompletion, kError, kInquiry };
  Kind kind = Kind::kAck;
  int address = 0;  ///< the camera's address (1..7)
  int socket = 0;
  int error = 0;                      ///< kError: 01, 02, 03, 04, 05 or 41
  std::vector<std::uint8_t> payload;  ///< kInquiry: the bytes between y0 50 and FF
};
/// One reply packet (ending in FF). Throws avsa::Error saying what is wrong with a malformed
/// one (no terminator, a bad header byte, an unknown type, a wrong length).
Reply decodeReply(std::span<const std::uint8_t> packet);
/// The pan and tilt units of a Pan-tiltPosInq reply (y0 50 0w 0w 0w 0w 0z 0z 0z 0z FF).
std::pair<int, int> panTiltUnits(const Reply& reply);
/// The zoom units of a CAM_ZoomPosInq reply (y0 50 0p 0q 0r 0s FF).
int zoomUnits(const Reply& reply);
/// What an error code means.
std::string errorText(int code);
/// Hex bytes for messages, e.g. "81 01 06 02 ... FF".
std::string hex(std::span<const std::uint8_t> bytes);

}  // namespace avsa::drivers::visca
