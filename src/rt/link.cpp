#include "rt/link.hpp"

#include "rt/refusal.hpp"
#include "rt/serial_hardware.hpp"
#include "rt/udp_hardware.hpp"

namespace dcservo::rt {

std::unique_ptr<Link> open_link(const Endpoint& endpoint, const AuthKey* key) {
  if (endpoint.kind == Endpoint::Kind::serial) {
    if (key != nullptr)
      throw refusal("--key: the serial link is not authenticated (a key applies to udp:// endpoints)");
    return std::make_unique<SerialHardware>(endpoint);
  }
  return std::make_unique<UdpHardware>(endpoint, key);
}

}  // namespace dcservo::rt
