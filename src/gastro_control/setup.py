from glob import glob

from setuptools import find_packages, setup

package_name = 'gastro_control'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='gastro developers',
    maintainer_email='gastro-dev@example.org',
    description=('Controllers for the gastric simulator: FH-SDRE, feedback linearization + LQR, '
                 'PD, open loop.'),
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'contact_force = gastro_ros.node_main:contact_force',
            'controller = gastro_ros.node_main:controller',
            'exciter = gastro_ros.node_main:exciter',
            'identify = gastro_control.identify:main',
            'tune = gastro_control.tune:main',
        ],
    },
)
