#include "rt/link.hpp"

#include "rt/serial_hardware.hpp"
#include "rt/udp_hardware.hpp"

namespace dcservo::rt {

std::unique_ptr<Link> open_link(const Endpoint& endpoint) {
  if (endpoint.kind == Endpoint::Kind::serial) return std::make_unique<SerialHardware>(endpoint);
  return std::make_unique<UdpHardware>(endpoint);
}

}  // namespace dcservo::rt
