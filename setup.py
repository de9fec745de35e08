"""setuptools hook of pyproject.toml: builds dcservo._dcservo with CMake.

The CMake build folder lies outside the source tree and is keyed by the
source tree's path, so a copied or moved checkout never meets another tree's
CMake cache: <base>/<name>-<hash of the path>, where <base> is
DCSERVO_PIP_BUILD_DIR if set, else $XDG_CACHE_HOME/dcservo/pip-build
(~/.cache/dcservo/pip-build). The folder is kept between installs, so a second
`pip install` of the same tree only relinks; setuptools' own folders go inside
it. The edge library is linked statically into the module
(-DDCSERVO_SHARED_LIBS=OFF): the wheel needs no libdcservo.so. The wheel also
carries the scenario files and the example motor (dcservo.data_path) and
py.typed. ccache is used when installed; CMAKE_ARGS adds configure options.
"""
import hashlib
import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent


def build_folder() -> Path:
    base = os.environ.get("DCSERVO_PIP_BUILD_DIR")
    if base is None:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "dcservo" / "pip-build"
    key = hashlib.sha256(os.fsencode(ROOT)).hexdigest()[:12]
    return Path(base).resolve() / f"{ROOT.name}-{key}"


BUILD = build_folder()


def same_source(build: Path) -> bool:
    """False if build holds a CMake cache of another source tree (then it is rebuilt)."""
    cache = build / "CMakeCache.txt"
    if not cache.exists():
        return True
    for line in cache.read_text(errors="replace").splitlines():
        if line.startswith("CMAKE_HOME_DIRECTORY:"):
            return Path(line.partition("=")[2]).resolve() == ROOT
    return False


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        target = Path(self.get_ext_fullpath(ext.name)).resolve()
        build = BUILD / "cmake"
        if not same_source(build):
            shutil.rmtree(build)
        configure = ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                     f"-DPython_EXECUTABLE={sys.executable}", "-DDCSERVO_BUILD_PYTHON=ON", "-DDCSERVO_SHARED_LIBS=OFF",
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


class BuildPyWithData(build_py):
    """The pure-Python files plus dcservo/_data: scenarios/ and examples/lab-motor.toml."""

    def run(self):
        super().run()
        data = Path(self.build_lib) / "dcservo" / "_data"
        shutil.rmtree(data, ignore_errors=True)
        shutil.copytree(ROOT / "scenarios", data / "scenarios", ignore=shutil.ignore_patterns("*.py", "__pycache__"))
        (data / "examples").mkdir(parents=True)
        shutil.copy2(ROOT / "examples" / "lab-motor.toml", data / "examples" / "lab-motor.toml")


setup(ext_modules=[Extension("dcservo._dcservo", sources=[])],
      cmdclass={"build_ext": CMakeBuild, "build_py": BuildPyWithData},
      options={"build": {"build_base": str(BUILD / "setuptools")}, "egg_info": {"egg_base": str(BUILD / "setuptools")}})
