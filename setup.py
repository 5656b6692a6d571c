"""Builds dexelmill._core with CMake (the project's own build, target dexelmill_python) and packages
python/dexelmill with it. Used by `pip install --no-build-isolation .`."""
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = os.path.abspath(os.path.join(self.build_temp, "cmake"))
        os.makedirs(build, exist_ok=True)
        subprocess.check_call(["cmake", "-S", ROOT, "-B", build, "-DCMAKE_BUILD_TYPE=Release",
                               "-DDEXELMILL_TESTS=OFF", "-DDEXELMILL_BENCH=OFF",
                               f"-DPYTHON_EXECUTABLE={sys.executable}"])
        subprocess.check_call(["cmake", "--build", build, "--target", "dexelmill_python", "-j2"])
        built = os.path.join(build, "python", "dexelmill")
        target = os.path.dirname(os.path.abspath(self.get_ext_fullpath(ext.name)))
        os.makedirs(target, exist_ok=True)
        for f in os.listdir(built):
            if f.startswith("_core") and f.endswith(".so"):
                shutil.copy2(os.path.join(built, f), os.path.join(target, f))


setup(
    packages=["dexelmill"],
    package_dir={"": "python"},
    package_data={"dexelmill": ["_core.pyi", "py.typed"]},
    ext_modules=[Extension("dexelmill._core", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
)
