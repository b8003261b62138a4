from setuptools import find_packages, setup

package_name = "edt_controller_ros"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="EDT simulator team",
    maintainer_email="edt-sim@users.noreply.github.com",
    description="Swappable current controllers for the EDT simulator: pure laws behind one shared ROS 2 node wrapper.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "on_off = edt_controller_ros.cli:on_off",
            "passive = edt_controller_ros.cli:passive",
            "always_on = edt_controller_ros.cli:always_on",
            "libration_damper = edt_controller_ros.cli:libration_damper",
            "energy_rate = edt_controller_ros.cli:energy_rate",
            "libration_modulator = edt_controller_ros.cli:libration_modulator",
            "controller = edt_controller_ros.cli:controller",
        ],
        # the laws ./edt and the `controller` executable find by name (edt_controller_ros.plugins);
        # a separately installed package adds its own to this group the same way
        "edt_controller_ros.laws": [
            "on_off = edt_controller_ros.laws.on_off:OnOffLaw",
            "passive = edt_controller_ros.laws.passive:PassiveLaw",
            "always_on = edt_controller_ros.laws.always_on:AlwaysOnLaw",
            "libration_damper = edt_controller_ros.laws.libration_damper:LibrationDamperLaw",
            "energy_rate = edt_controller_ros.laws.energy_rate:EnergyRateLaw",
            "libration_modulator = "
            "edt_controller_ros.laws.libration_modulator:LibrationModulatorLaw",
        ],
    },
)
