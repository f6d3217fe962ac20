"""ament_python package rov_sim; also installs with plain `pip install -e`."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'rov_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['config/*.yaml', 'scenarios/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob(package_name + '/config/*.yaml')),
    ],
    install_requires=[
        'setuptools',
        'numpy',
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
    description='ROV plant simulator: the model (1)-(3) of rov_model with thruster dynamics and '
    'saturation, the faults W(t), marine current and disturbances of a rov_scenario scenario, '
    'IMU-grade sensor noise; simulator node.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sim_node = rov_sim.sim_node:main',
        ],
    },
)
