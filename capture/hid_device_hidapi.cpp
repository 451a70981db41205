// The one file that talks to hidapi (hidraw backend): enumeration and reading input reports.
// hidapi's NULL / -1 results become InputErrors or ReadStatus::kDisconnected here.

#include <hidapi.h>

#include <algorithm>
#include <cwchar>

#include "capture/hid_device.h"
#include "core/errors.h"

namespace glovebake {
namespace {

// wchar_t is UTF-32 on Linux; hidapi hands out wide strings.
std::string utf8(const wchar_t* text) {
  std::string out;
  if (!text) return out;
  for (; *text; ++text) {
    auto c = static_cast<std::uint32_t>(*text);
    if (c > 0x10FFFF || (c >= 0xD800 && c <= 0xDFFF)) c = 0xFFFD;
    if (c < 0x80) {
      out += static_cast<char>(c);
    } else if (c < 0x800) {
      out += static_cast<char>(0xC0 | (c >> 6));
      out += static_cast<char>(0x80 | (c & 0x3F));
    } else if (c < 0x10000) {
      out += static_cast<char>(0xE0 | (c >> 12));
      out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (c & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (c >> 18));
      out += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (c & 0x3F));
    }
  }
  return out;
}

void init_hidapi() {
  // hid_exit is left to process exit: devices may outlive any one scope.
  static const int status = hid_init();
  if (status != 0) throw InputError("hidapi", "", "cannot initialise: " + utf8(hid_error(nullptr)));
}

HidDeviceInfo to_info(const hid_device_info& d) {
  HidDeviceInfo info;
  info.vendor_id = d.vendor_id;
  info.product_id = d.product_id;
  info.manufacturer = utf8(d.manufacturer_string);
  info.product = utf8(d.product_string);
  info.serial = utf8(d.serial_number);
  info.usage_page = d.usage_page;
  info.usage = d.usage;
  info.interface_number = d.interface_number;
  info.path = d.path ? d.path : "";
  return info;
}

class HidapiDevice final : public HidDevice {
 public:
  HidapiDevice(hid_device* handle, HidDeviceInfo info) : handle_(handle), info_(std::move(info)) {}
  ~HidapiDevice() override { hid_close(handle_); }
  HidapiDevice(const HidapiDevice&) = delete;
  HidapiDevice& operator=(const HidapiDevice&) = delete;

  const HidDeviceInfo& info() const override { return info_; }

  ReadStatus read(std::vector<std::uint8_t>& report, int timeout_ms, std::string& error) override {
    if (gone_) return ReadStatus::kDisconnected;
    report.resize(kMaxReportBytes);
    const int n = hid_read_timeout(handle_, report.data(), report.size(), timeout_ms);
    if (n < 0) {
      // hidraw reports an unplug as a poll error or a failed read(); either ends the take.
      gone_ = true;
      error = utf8(hid_error(handle_));
      if (error.empty()) error = "read failed";
      return ReadStatus::kDisconnected;
    }
    report.resize(static_cast<std::size_t>(n));
    return n == 0 ? ReadStatus::kTimeout : ReadStatus::kReport;
  }

 private:
  static constexpr std::size_t kMaxReportBytes = 4096;
  hid_device* handle_;
  HidDeviceInfo info_;
  bool gone_ = false;
};

}  // namespace

std::vector<HidDeviceInfo> list_hid_devices() {
  init_hidapi();
  std::vector<HidDeviceInfo> devices;
  hid_device_info* list = hid_enumerate(0, 0);
  for (hid_device_info* d = list; d; d = d->next) devices.push_back(to_info(*d));
  hid_free_enumeration(list);
  return devices;
}

std::unique_ptr<HidDevice> open_hid_device(const DeviceSelector& selector) {
  const std::string name =
      selector.path.empty() ? format_vid_pid(selector.vendor_id, selector.product_id) +
                                  (selector.interface_number >= 0
                                       ? " interface " + std::to_string(selector.interface_number)
                                       : "")
                            : selector.path;
  std::vector<HidDeviceInfo> matches;
  for (auto& info : list_hid_devices()) {
    const bool match = selector.path.empty()
                           ? info.vendor_id == selector.vendor_id &&
                                 info.product_id == selector.product_id &&
                                 (selector.interface_number < 0 ||
                                  info.interface_number == selector.interface_number)
                           : info.path == selector.path;
    if (match) matches.push_back(std::move(info));
  }
  if (matches.empty()) {
    throw InputError(name, "", "no such HID device (see `glovebake devices`; is it plugged in?)");
  }
  if (matches.size() > 1) {
    std::string paths;
    for (const auto& m : matches) {
      paths += (paths.empty() ? "" : ", ") + m.path + " (interface " +
               std::to_string(m.interface_number) + ")";
    }
    throw InputError(name, "",
                     std::to_string(matches.size()) + " HID devices match: " + paths +
                         "; choose one with --path or the profile's device.interface");
  }
  hid_device* handle = hid_open_path(matches[0].path.c_str());
  if (!handle) {
    std::string why = utf8(hid_error(nullptr));
    throw InputError(name, "",
                     "cannot open HID device " + matches[0].path + (why.empty() ? "" : ": " + why) +
                         " (no read permission? a udev rule can grant access to /dev/hidraw*)");
  }
  return std::make_unique<HidapiDevice>(handle, std::move(matches[0]));
}

}  // namespace glovebake
