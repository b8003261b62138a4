from setuptools import find_packages, setup

package_name = "edt_validation"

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
    description="Input validation of the EDT simulator, without ROS: named validators, one-line messages and the strict typing of YAML values.",
    license="Apache-2.0",
    entry_points={"console_scripts": []},
)
