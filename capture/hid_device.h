#pragma once
// A HID device as capture sees it: an abstract source of input reports, so that tests can
// stand a fake device where the glove would be. The hidapi implementation lives in
// hid_device_hidapi.cpp and is the only code that touches hidapi.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "capture/record_source.h"

namespace glovebake {

struct HidDeviceInfo {
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  std::string manufacturer;  // UTF-8; empty when the device reports none
  std::string product;
  std::string serial;
  std::uint16_t usage_page = 0;
  std::uint16_t usage = 0;
  int interface_number = -1;  // -1 when not a USB device
  std::string path;           // e.g. /dev/hidraw3; what --path takes
};

/// A record is one input report, report id first when the device numbers its reports.
class HidDevice : public RecordSource {
 public:
  virtual const HidDeviceInfo& info() const = 0;
};

/// Which device to open: a path, or vendor/product id with an optional USB interface.
struct DeviceSelector {
  std::string path;  // when set, the ids are ignored
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  int interface_number = -1;  // -1: any; several matches without one are an error
};

/// Every HID device hidapi can see, in hidapi's order. InputError when hidapi fails.
std::vector<HidDeviceInfo> list_hid_devices();

/// Opens the device. Not found, ambiguous (several interfaces match) or not openable (often
/// /dev/hidraw* permissions) is an InputError whose source names the device.
std::unique_ptr<HidDevice> open_hid_device(const DeviceSelector& selector);

/// "16c0" or "0x16C0" (1-4 hex digits) as a number; nullopt otherwise.
std::optional<std::uint16_t> parse_hex_id(std::string_view text);

/// "16c0:0486" (lsusb's form).
std::optional<std::pair<std::uint16_t, std::uint16_t>> parse_vid_pid(std::string_view text);

/// "16c0:0486", lower case, four digits each.
std::string format_vid_pid(std::uint16_t vendor_id, std::uint16_t product_id);

}  // namespace glovebake
