from glob import glob

from setuptools import find_packages, setup

package_name = "edt_sim_ros"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
        ("share/" + package_name + "/sweeps", glob("sweeps/*.yaml")),
        ("share/" + package_name + "/params", glob("params/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="EDT simulator team",
    maintainer_email="edt-sim@users.noreply.github.com",
    description="Electrodynamic tether simulator: a ROS-free numerical core and the ROS 2 sim node.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "edt = edt_sim_ros.cli.main:main",
            "sim = edt_sim_ros.nodes.sim:main",
            "record = edt_sim_ros.cli.record:main",
            "play = edt_sim_ros.cli.play:main",
        ],
    },
)
