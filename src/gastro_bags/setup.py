from glob import glob

from setuptools import find_packages, setup

package_name = 'gastro_bags'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml') + glob('config/*.xml')),
        # a plain command on PATH once the workspace is sourced (colcon adds <prefix>/bin)
        ('bin', ['bin/gastro-analyze']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='gastro developers',
    maintainer_email='gastro-dev@example.org',
    description=('rosbag2 recorder (rosbags) that survives SIGKILL, and replay analysis with the '
                 'paper tables and figures.'),
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'recorder = gastro_ros.node_main:recorder',
            'analyze = gastro_bags.cli:main',
            'play = gastro_ros.node_main:play',
        ],
    },
)
