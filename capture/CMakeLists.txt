# Live capture from a HID or serial glove: device profiles, report decoding, serial packet
# framing, the raw log, crash-safe take files, replay. hidapi (hidraw backend) is used in
# hid_device_hidapi.cpp only; termios in serial_port.cpp.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
find_package(Threads REQUIRED)

add_library(glovebake_capture STATIC
  append_file.cpp
  capture_take.cpp
  decode_report.cpp
  glove_profile.cpp
  hid_device.cpp
  hid_device_hidapi.cpp
  hid_log.cpp
  packet_framer.cpp
  record_decoder.cpp
  replay_hid_log.cpp
  serial_port.cpp
  take_files.cpp
)
add_library(glovebake::capture ALIAS glovebake_capture)
target_link_libraries(glovebake_capture PUBLIC glovebake::importers glovebake::core Threads::Threads
                                        PRIVATE nlohmann_json::nlohmann_json)
glovebake_defaults(glovebake_capture)
target_link_libraries(glovebake_capture PRIVATE PkgConfig::HIDAPI)
