"""ament_python package ros_param_file; also installs with plain `pip install -e`."""

from setuptools import find_packages, setup

package_name = 'ros_param_file'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools', 'pyyaml'],
    # colcon test runs test/ with pytest when pytest is a test dependency
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='ROV AFTC maintainers',
    maintainer_email='maintainers@rov-aftc.example',
    description='ROS 2 parameter files (the --params-file format) read without ROS: rcl scalar '
    'typing, '
    'node-name matching, flat dotted names.',
    license='Apache-2.0',
)
