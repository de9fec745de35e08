// dcservo._dcservo._cli(argv): the `dcservo` command line (src/cli/main.cpp)
// run in this process, for `python3 -m dcservo` and the `dcservo` console
// script of a pip install: one CLI, not a second one.
#include <iostream>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "../src/cli/command.hpp"
#include "bind.hpp"

namespace py = pybind11;

namespace dcservo::python {

void bind_cli(py::module_& m) {
  m.def(
      "_cli",
      [](const std::vector<std::string>& args) {
        std::vector<std::string> copy = args;
        std::vector<char*> argv;
        for (auto& a : copy) argv.push_back(a.data());
        argv.push_back(nullptr);
        int status = 0;
        {
          py::gil_scoped_release release;
          status = dcservo::cli::run_cli(int(copy.size()), argv.data());
          std::cout.flush();
          std::cerr.flush();
        }
        return status;
      },
      py::arg("argv"), "Runs `dcservo` with argv (argv[0] is the program name); returns the exit status.");
}

}  // namespace dcservo::python
