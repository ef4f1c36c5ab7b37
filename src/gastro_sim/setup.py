from glob import glob

from setuptools import find_packages, setup

package_name = 'gastro_sim'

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
    description=('Simulated rig: truth plant, pneumatics, sensor model, food content, lockstep sim '
                 'time.'),
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'sim = gastro_ros.node_main:sim',
            'graph = gastro_ros.node_main:graph',
            'batch = gastro_sim.batch:main',
            'sweep = gastro_sim.sweep_cli:main',
            'fit_paper = gastro_sim.fit_paper:main',
        ],
    },
)
