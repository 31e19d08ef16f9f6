#include "avsa/drivers/visca.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "avsa/common/error.hpp"

namespace avsa::drivers::visca {
namespace {

void checkAddress(int address) {
  if (address < 1 || address > 7)
    throw Error("VISCA: address " + std::to_string(address) + ": expected 1 to 7");
}

int fromNibbles(std::span<const std::uint8_t> b, bool is_signed) {
  int v = 0;
  for (std::uint8_t x : b) {
    if (x > 0x0F) throw Error("VISCA: position byte " + hex(b) + ": expected nibbles 0x00..0x0F");
    v = (v << 4) | x;
  }
  return is_signed ? static_cast<std::int16_t>(static_cast<std::uint16_t>(v)) : v;
}

}  // namespace

void appendNibbles(Packet& p, int value) {
  const auto v = static_cast<std::uint16_t>(static_cast<std::int16_t>(value));
  for (int shift : {12, 8, 4, 0}) p.push_back(static_cast<std::uint8_t>((v >> shift) & 0x0F));
}

int degreesToUnits(double degrees) {
  return static_cast<int>(std::lround(degrees * kUnitsPerDegree));
}
double unitsToDegrees(int units) {
  return units / kUnitsPerDegree;
}
int zoomToUnits(double factor, double zoom_max) {
  const double f = std::clamp((factor - 1.0) / (zoom_max - 1.0), 0.0, 1.0);
  return static_cast<int>(std::lround(kZoomWideUnits + f * (kZoomTeleUnits - kZoomWideUnits)));
}
double unitsToZoom(int units, double zoom_max) {
  const double f = static_cast<double>(units - kZoomWideUnits) / (kZoomTeleUnits - kZoomWideUnits);
  return 1.0 + std::clamp(f, 0.0, 1.0) * (zoom_max - 1.0);
}

Packet panTiltAbsolute(int address, int pan_speed, int tilt_speed, int pan_units, int tilt_units) {
  checkAddress(address);
  if (pan_speed < 1 || pan_speed > 0x18 || tilt_speed < 1 || tilt_speed > 0x17)
    throw Error("VISCA: pan-tilt speed: expected pan 0x01..0x18, tilt 0x01..0x17");
  if (std::abs(pan_units) > 0x7FFF || std::abs(tilt_units) > 0x7FFF)
    throw Error("VISCA: pan-tilt position out of the 16-bit range");
  Packet p = {static_cast<std::uint8_t>(0x80 | address),
              0x01,
              0x06,
              0x02,
              static_cast<std::uint8_t>(pan_speed),
              static_cast<std::uint8_t>(tilt_speed)};
  appendNibbles(p, pan_units);
  appendNibbles(p, tilt_units);
  p.push_back(0xFF);
  return p;
}

Packet zoomDirect(int address, int zoom_units) {
  checkAddress(address);
  if (zoom_units < 0 || zoom_units > 0xFFFF)
    throw Error("VISCA: zoom position: expected 0..0xFFFF");
  Packet p = {static_cast<std::uint8_t>(0x80 | address), 0x01, 0x04, 0x47};
  appendNibbles(p, zoom_units);
  p.push_back(0xFF);
  return p;
}

Packet panTiltPositionInquiry(int address) {
  checkAddress(address);
  return {static_cast<std::uint8_t>(0x80 | address), 0x09, 0x06, 0x12, 0xFF};
}

Packet zoomPositionInquiry(int address) {
  checkAddress(address);
  return {static_cast<std::uint8_t>(0x80 | address), 0x09, 0x04, 0x47, 0xFF};
}

Reply decodeReply(std::span<const std::uint8_t> b) {
  const auto bad = [&](const std::string& why) {
    return Error("VISCA: malformed reply " + hex(b) + ": " + why);
  };
  if (b.size() < 3) throw bad("shorter than 3 bytes");
  if (b.back() != 0xFF) throw bad("no FF terminator");
  if (std::find(b.begin(), b.end() - 1, 0xFF) != b.end() - 1) throw bad("FF inside the packet");
  if ((b[0] & 0x80) == 0 || (b[0] & 0x0F) != 0 || (b[0] >> 4) < 9)
    throw bad("header must be z0 with z = address + 8 (0x90..0xF0)");
  Reply r;
  r.address = (b[0] >> 4) - 8;
  r.socket = b[1] & 0x0F;
  switch (b[1] & 0xF0) {
    case 0x40:
      if (b.size() != 3) throw bad("an acknowledge is 3 bytes");
      r.kind = Reply::Kind::kAck;
      break;
    case 0x50:
      r.kind = b.size() == 3 ? Reply::Kind::kCompletion : Reply::Kind::kInquiry;
      r.payload.assign(b.begin() + 2, b.end() - 1);
      break;
    case 0x60:
      if (b.size() != 4) throw bad("an error is 4 bytes");
      r.kind = Reply::Kind::kError;
      r.error = b[2];
      break;
    default:
      throw bad("unknown reply type (expected 4y, 5y or 6y)");
  }
  return r;
}

std::pair<int, int> panTiltUnits(const Reply& r) {
  if (r.kind != Reply::Kind::kInquiry || r.payload.size() != 8)
    throw Error("VISCA: a pan-tilt position reply has 8 data bytes (y0 50 0w0w0w0w 0z0z0z0z FF)");
  return {fromNibbles(std::span(r.payload).first(4), true),
          fromNibbles(std::span(r.payload).last(4), true)};
}

int zoomUnits(const Reply& r) {
  if (r.kind != Reply::Kind::kInquiry || r.payload.size() != 4)
    throw Error("VISCA: a zoom position reply has 4 data bytes (y0 50 0p 0q 0r 0s FF)");
  return fromNibbles(r.payload, false);
}

std::string errorText(int code) {
  switch (code) {
    case 0x01:
      return "message length error";
    case 0x02:
      return "syntax error";
    case 0x03:
      return "command buffer full";
    case 0x04:
      return "command cancelled";
    case 0x05:
      return "no socket (to be cancelled)";
    case 0x41:
      return "command not executable";
    default:
      return "unknown error " + std::to_string(code);
  }
}

std::string hex(std::span<const std::uint8_t> bytes) {
  std::string s;
  char b[4];
  for (std::uint8_t x : bytes) {
    std::snprintf(b, sizeof(b), "%02X", x);
    if (!s.empty()) s += ' ';
    s += b;
  }
  return s;
}

}  // namespace avsa::drivers::visca
