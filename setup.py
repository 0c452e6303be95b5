"""setuptools glue of `pip install .` (pyproject.toml): the extension rinskit._core is built by
the project's CMake (target rinskit_python, Release, no tests or benchmarks, ccache when
present) and its _core*.so copied beside the package's Python files. The version is the one
constant of CMakeLists.txt's project(VERSION), as rinskit.__version__ reports it.

Environment: RINSKIT_CMAKE_BUILD_DIR (the CMake build folder; default under build/),
CMAKE_BUILD_PARALLEL_LEVEL (jobs; default all cores), RINSKIT_CMAKE_ARGS (extra -D options)."""
import glob
import os
import re
import shlex
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = os.path.dirname(os.path.abspath(__file__))


def version():
    """project(rinskit VERSION x.y.z) of CMakeLists.txt."""
    with open(os.path.join(HERE, "CMakeLists.txt")) as f:
        m = re.search(r"project\(\s*rinskit\s+VERSION\s+([0-9.]+)", f.read())
    if not m:
        raise RuntimeError("CMakeLists.txt states no project(rinskit VERSION ...)")
    return m.group(1)


class CMakeExtension(Extension):
    """An extension that CMake builds (no sources for setuptools to compile)."""

    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    """Configure and build the CMake target rinskit_python, then copy the module into place."""

    def build_extension(self, ext):
        build = os.environ.get("RINSKIT_CMAKE_BUILD_DIR") or os.path.join(HERE, "build", "pip")
        build = os.path.abspath(build)
        configure = ["cmake", "-S", HERE, "-B", build, "-DCMAKE_BUILD_TYPE=Release", "-DRINSKIT_BUILD_TESTS=OFF",
                     "-DRINSKIT_BUILD_BENCH=OFF", "-DRINSKIT_BUILD_PYTHON=ON",
                     f"-DPython3_EXECUTABLE={sys.executable}"]
        configure += shlex.split(os.environ.get("RINSKIT_CMAKE_ARGS", ""))
        subprocess.check_call(configure)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL") or str(os.cpu_count() or 1)
        subprocess.check_call(["cmake", "--build", build, "--target", "rinskit_python", "-j", jobs])
        built = glob.glob(os.path.join(build, "python", "rinskit", "_core*.so"))
        if len(built) != 1:
            raise RuntimeError(f"expected one _core*.so in {build}/python/rinskit, found {built}")
        dest = os.path.abspath(self.get_ext_fullpath(ext.name))
        os.makedirs(os.path.dirname(dest), exist_ok=True)
        shutil.copyfile(built[0], dest)


setup(version=version(), ext_modules=[CMakeExtension("rinskit._core")], cmdclass={"build_ext": CMakeBuild})
