from setuptools import find_packages, setup

package_name = 'gastro_testing'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='gastro developers',
    maintainer_email='gastro-dev@example.org',
    description=('Test-only support for gastro: register-level fakes of the rig, synthetic '
                 'bags, node processes on an isolated DDS domain.'),
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        # bus:=fake:<options> in the sensors and actuation nodes (gastro_description.bus_providers)
        'gastro_sensors.buses': [
            'fake = gastro_testing.rig_buses:open_fake_sensor_bus',
        ],
        'gastro_actuation.buses': [
            'fake = gastro_testing.rig_buses:open_fake_actuation_bus',
        ],
        # a stopped test run leaves no process behind (gastro_testing.pytest_plugin)
        'pytest11': [
            'gastro_testing = gastro_testing.pytest_plugin',
        ],
        'console_scripts': [
        ],
    },
)
