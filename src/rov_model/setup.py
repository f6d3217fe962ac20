"""ament_python package rov_model; also installs with plain `pip install -e`."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'rov_model'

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
    install_requires=['setuptools', 'numpy', 'ros_param_file'],
    # colcon test runs test/ with pytest when pytest is a test dependency
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='ROV AFTC maintainers',
    maintainer_email='maintainers@rov-aftc.example',
    description='The ROV as a vehicle description without middleware: surge/sway/yaw model '
    '(1)-(3), thruster '
    'geometry B(psi) and its null space, thruster limits, heading unwrapping, vehicle.yaml.',
    license='Apache-2.0',
)
