#include <cstdio>
#include <iostream>

#include "capture/hid_device.h"
#include "capture/serial_port.h"
#include "cli/commands.h"

namespace glovebake::cli {
namespace {

std::string hex4(std::uint16_t value) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "0x%04x", value);
  return buffer;
}

std::string or_none(const std::string& text) { return text.empty() ? "-" : "\"" + text + "\""; }

int run_devices(Args& args) {
  auto rest = args.positionals();
  args.finish();
  if (!rest.empty()) throw UsageError("unexpected argument '" + rest[0] + "'");
  const auto devices = list_hid_devices();
  if (devices.empty()) {
    std::cout << "no HID devices found (none plugged in, or no access to /dev/hidraw*)\n";
  } else {
    std::cout << devices.size() << " HID device" << (devices.size() == 1 ? "" : "s") << ":\n";
  }
  for (const auto& d : devices) {
    std::cout << "  " << format_vid_pid(d.vendor_id, d.product_id) << "  manufacturer "
              << or_none(d.manufacturer) << "  product " << or_none(d.product) << "  serial "
              << or_none(d.serial) << "\n"
              << "             usage page " << hex4(d.usage_page) << "  usage " << hex4(d.usage)
              << "  interface " << d.interface_number << "  path " << d.path << "\n";
  }
  const auto ports = list_serial_ports();
  if (ports.empty()) {
    std::cout << "no serial ports found (/dev/ttyUSB*, /dev/ttyACM*, /dev/rfcomm*)\n";
  } else {
    std::cout << ports.size() << " serial port" << (ports.size() == 1 ? "" : "s") << ":\n";
  }
  for (const auto& p : ports)
    std::cout << "  " << p.path << (p.stable.empty() ? "" : "  " + p.stable) << "\n";
  return 0;
}

}  // namespace

const Command kDevicesCommand = {
    "devices", "list the HID devices and serial ports a glove can be captured from",
    "usage: glovebake devices\n\n"
    "Lists every HID device hidapi sees: vendor:product id (what `glovebake capture --device`\n"
    "takes), manufacturer, product, serial, usage page and usage, USB interface and the path\n"
    "(what `glovebake capture --path` takes). Then the USB and Bluetooth serial ports (what\n"
    "`glovebake capture --serial` takes), each with its stable /dev/serial/by-id name if udev\n"
    "made one. No device is not an error (exit 0). No options.\n\n"
    "example: glovebake devices\n",
    run_devices};

}  // namespace glovebake::cli
