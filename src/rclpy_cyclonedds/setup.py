"""ament_python package rclpy_cyclonedds; also installs with plain `pip install -e`."""

from setuptools import find_packages, setup

package_name = 'rclpy_cyclonedds'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools', 'numpy', 'pyyaml', 'cyclonedds', 'ros_param_file'],
    # colcon test runs test/ with pytest when pytest is a test dependency
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='ROV AFTC maintainers',
    maintainer_email='maintainers@rov-aftc.example',
    description="An rclpy-compatible runtime on Cyclone DDS: rclpy's API subset (nodes, topics, "
    'services, '
    "parameters, executors, clocks) on ROS 2's DDS mapping, with the Jazzy message definitions it "
    'knows and their REP 2011 type hashes, for machines without ROS 2.',
    license='Apache-2.0',
)
