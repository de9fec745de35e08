"""setuptools hook of pyproject.toml: builds dcservo._dcservo with CMake.

The CMake build folder is DCSERVO_PIP_BUILD_DIR (default build-pip in the
source tree), kept between installs so a second `pip install` only relinks;
setuptools' own folders go inside it. ccache is used when installed (a build
folder at the same depth as the developer's build/ shares its cache entries);
CMAKE_ARGS adds configure options.
"""
import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent
BUILD = Path(os.environ.get("DCSERVO_PIP_BUILD_DIR", ROOT / "build-pip")).resolve()


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        target = Path(self.get_ext_fullpath(ext.name)).resolve()
        build = BUILD
        configure = ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                     f"-DPython_EXECUTABLE={sys.executable}", "-DDCSERVO_BUILD_PYTHON=ON",
                     "-DDCSERVO_BUILD_TESTS=OFF", "-DDCSERVO_BUILD_BENCHMARKS=OFF", "-DDCSERVO_BUILD_EXAMPLES=OFF"]
        if shutil.which("ccache"):
            configure.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
        configure += shlex.split(os.environ.get("CMAKE_ARGS", ""))
        subprocess.run(configure, check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build), "--target", "dcservo_python", "-j", jobs], check=True)
        built = sorted((build / "python" / "dcservo").glob("_dcservo*.so"))
        if not built:
            raise RuntimeError(f"CMake built no _dcservo*.so in {build / 'python' / 'dcservo'}")
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built[0], target)


setup(ext_modules=[Extension("dcservo._dcservo", sources=[])],
      cmdclass={"build_ext": CMakeBuild},
      options={"build": {"build_base": str(BUILD / "setuptools")}, "egg_info": {"egg_base": str(BUILD / "setuptools")}})
