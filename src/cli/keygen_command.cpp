// `dcservo keygen FILE`: a new random key for the authenticated UDP link
// (docs/hardware.md "Keys"): 64 hex digits on one line, mode 0600; an
// existing FILE is never overwritten (exit 2).
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "rt/auth_key.hpp"

namespace dcservo::cli {

Command add_keygen_command(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("keygen", "Write a new key file for rt --key and virtual-motor --key");
  cmd->add_option("FILE", *file, "Key file to create (mode 0600; never overwritten)")->required();
  return {cmd, [file] {
            rt::write_new_key_file(*file);
            std::cout << "wrote a new key to " << *file << " (mode 0600); give the same file to rt --key and the board\n";
            return 0;
          }};
}

}  // namespace dcservo::cli
