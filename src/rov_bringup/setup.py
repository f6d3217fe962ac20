"""ament_python package rov_bringup; also installs with plain `pip install -e`."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'rov_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['config/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob(package_name + '/config/*.yaml')),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
    ],
    install_requires=[
        'setuptools',
        'numpy',
        'pyyaml',
        'matplotlib',
        'mcap',
        'ros_param_file',
        'rov_model',
        'rov_msgs_py',
        'rov_scenario',
        'rov_sim',
        'rov_driver',
        'rov_control',
        'rov_fdd',
    ],
    # colcon test runs test/ with pytest when pytest is a test dependency
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='ROV AFTC maintainers',
    maintainer_email='maintainers@rov-aftc.example',
    description='Bring-up of the node graph: its node table, process layouts and launch file, '
    'run_graph with its recorder and report.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'run_graph = rov_bringup.run_graph:main',
            'rov_container = rov_bringup.container:main',
        ],
    },
)
