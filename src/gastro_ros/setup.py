from setuptools import find_packages, setup

package_name = 'gastro_ros'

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
    description=('ROS 2 plumbing every gastro node shares: QoS, topic names, start-up and '
                 'spinning, /diagnostics publishing, burst subscriptions, the CDR fast path.'),
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
        ],
    },
)
