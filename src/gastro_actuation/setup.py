from glob import glob

from setuptools import find_packages, setup

package_name = 'gastro_actuation'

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
    description=('Pressure/vacuum regulators and solenoids over I2C (PCA9685, MCP4728, '
                 'MCP23017) with every safety rule.'),
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'actuation = gastro_ros.node_main:actuation',
        ],
    },
)
