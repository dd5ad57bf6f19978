"""pip install . -- builds umbra's Python package with the project's own
CMake build (the extension links the static libumbra), offline:

    pip install --no-build-isolation .

(Debian 12: python3-setuptools, python3-wheel, python3-dev, python3-numpy,
cmake and the libraries scripts/setup.sh installs.)"""
import os
import re
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = os.path.dirname(os.path.abspath(__file__))
# setuptools' own build files go beside CMake's build trees, not into build/.
os.makedirs(os.path.join(HERE, "build-pip"), exist_ok=True)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        package_dir = os.path.dirname(os.path.abspath(self.get_ext_fullpath(ext.name)))
        build = os.path.abspath(os.path.join(self.build_temp, "cmake"))
        subprocess.check_call(["cmake", "-S", HERE, "-B", build, "-DCMAKE_BUILD_TYPE=Release", "-DBUILD_TESTING=OFF",
                               "-DUMBRA_PYTHON=ON", "-DPython3_EXECUTABLE=" + sys.executable,
                               "-DUMBRA_PYTHON_DIR=" + package_dir])
        subprocess.check_call(["cmake", "--build", build, "--target", "umbra_python", "umbra_python_files",
                               "-j", str(os.cpu_count() or 2)])


setup(
    name="umbra",
    version=re.search(r'#define UMBRA_VERSION "([^"]+)"', open(os.path.join(HERE, "include", "umbra.h")).read()).group(1),
    description="A volume renderer with volumetric shadows",
    packages=["umbra"],
    package_dir={"umbra": "python/umbra"},
    ext_modules=[Extension("umbra._umbra", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": "build-pip"}, "egg_info": {"egg_base": "build-pip"}},
    python_requires=">=3.9",
    install_requires=["numpy"],
)
