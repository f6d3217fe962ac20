"""ament_python package rov_control; also installs with plain `pip install -e`."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'rov_control'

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
        'scipy',
        'qpsolvers',
        'osqp',
        'rov_model',
        'rov_msgs_py',
    ],
    # colcon test runs test/ with pytest when pytest is a test dependency
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='ROV AFTC maintainers',
    maintainer_email='maintainers@rov-aftc.example',
    description='Backstepping trajectory-tracking controller, reference generator with '
    'freeze/hold, constrained control allocation (4)-(5); controller node.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'controller_node = rov_control.controller_node:main',
        ],
    },
)
