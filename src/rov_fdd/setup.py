"""ament_python package rov_fdd; also installs with plain `pip install -e`."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'rov_fdd'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['config/*.yaml', 'scenarios/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob(package_name + '/config/*.yaml')),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
    ],
    install_requires=[
        'setuptools',
        'numpy',
        'scipy',
        'ros_param_file',
        'rov_model',
        'rov_msgs_py',
    ],
    # colcon test runs test/ with pytest when pytest is a test dependency
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='ROV AFTC maintainers',
    maintainer_email='maintainers@rov-aftc.example',
    description='Fault detection and diagnosis: sliding mode observer detector (6)-(10), '
    'null-space active fault diagnosis (11), Goertzel isolation (15), fault '
    'identification, FDD supervisor; their nodes.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'detector_node = rov_fdd.detector_node:main',
            'isolator_node = rov_fdd.isolator_node:main',
            'supervisor_node = rov_fdd.supervisor_node:main',
        ],
    },
)
