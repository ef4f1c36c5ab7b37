from setuptools import find_packages, setup

package_name = 'gastro_console'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    # the page and the vendored uPlot (with its licence) live inside the Python package
    package_data={package_name: ['static/*', 'static/vendor/*']},
    include_package_data=True,
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='gastro developers',
    maintainer_email='gastro-dev@example.org',
    description='Operator console in the browser and a Foxglove-compatible live server.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'console = gastro_ros.node_main:console',
            'foxglove = gastro_ros.node_main:foxglove',
        ],
    },
)
