"""ament_python package rov_driver; also installs with plain `pip install -e`."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'rov_driver'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['config/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob(package_name + '/config/*.yaml')),
    ],
    install_requires=[
        'setuptools',
        'numpy',
        'pymavlink==2.4.50',  # the ArduSub driver; the version measured (requirements.txt),
        'pyyaml',
        'ros_param_file',
        'rov_model',
        'rov_msgs_py',
        'rov_scenario',
    ],
    # colcon test runs test/ with pytest when pytest is a test dependency
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='ROV AFTC maintainers',
    maintainer_email='maintainers@rov-aftc.example',
    description=(
        'The vehicle side on a real vehicle, without the simulator: the vehicle driver '
        '(navigation in, thruster forces out), the ArduSub driver (MAVLink) and the fault '
        'emulator.'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'vehicle_driver_node = rov_driver.vehicle_driver_node:main',
            'fault_emulator_node = rov_driver.fault_emulator_node:main',
            'ardusub_driver_node = rov_driver.ardusub_driver_node:main',
        ],
    },
)
