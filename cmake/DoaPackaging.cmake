# The doa-slamd Debian package (CPack DEB), for the build's architecture: arm64 from the
# aarch64 cross build, amd64 natively. `make package` (toolchain/make-packages) builds both.
# Contents: the binaries (daemon/CMakeLists.txt installs them), the unit, the configuration as
# a conffile under /etc/doa-slamd/, models under /usr/share/doa-slamd/models/, the board
# bring-up files under /usr/share/doa-slamd/firmware/, and the docs. The postinst creates the
# doa-slamd system user and enables the service.
include(GNUInstallDirs)

install(FILES ${PROJECT_SOURCE_DIR}/systemd/doa-slamd.service DESTINATION /lib/systemd/system
        COMPONENT daemon)
install(FILES ${PROJECT_SOURCE_DIR}/config/doa-slamd.toml DESTINATION /etc/doa-slamd
        COMPONENT daemon)
install(FILES ${PROJECT_SOURCE_DIR}/config/desk-replay.toml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doa-slamd/examples COMPONENT daemon)
# Trained weights (.doaw) as nn/ ships them; the folder exists even before any model does.
file(GLOB DOA_SHIPPED_MODELS ${PROJECT_SOURCE_DIR}/nn/models/*.doaw)
install(FILES ${PROJECT_SOURCE_DIR}/nn/models/README.md ${DOA_SHIPPED_MODELS}
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doa-slamd/models COMPONENT daemon)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/firmware/ DESTINATION ${CMAKE_INSTALL_DATADIR}/doa-slamd/firmware
        COMPONENT daemon USE_SOURCE_PERMISSIONS)
install(FILES ${PROJECT_SOURCE_DIR}/daemon/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/doa-slamd
        COMPONENT daemon)

if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(DOA_DEB_ARCH arm64)
else()
  set(DOA_DEB_ARCH amd64)
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME doa-slamd)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "doa-slam maintainers <doa-slam@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "2D lidar SLAM daemon with a learned degeneracy factor")
set(CPACK_PACKAGE_DESCRIPTION
    "doa-slamd reads an LSlidar M10P on a serial port and AgileX wheel odometry on CAN, runs a\
 GMapping-style particle filter with the DOA degeneracy factor, and publishes the pose, a status\
 and the map (PGM + YAML) over a Unix socket. doa-slamctl queries it.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${DOA_DEB_ARCH})
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# The shared libraries doa-slamd links (tests/daemon/check-deb-install checks that this list
# covers every NEEDED entry). Written out instead of dpkg-shlibdeps, which cannot read foreign
# binaries in a cross build.
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libc6 (>= 2.36), libstdc++6 (>= 12), libgcc-s1 (>= 3.0), libfmt9 (>= 9.1.0), libspdlog1.10 (>= 1:1.10.0), libtomlplusplus3 (>= 3.3.0), libserialport0 (>= 0.1.1), zlib1g (>= 1:1.2.0), libzstd1 (>= 1.5.0)")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "can-utils")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_SOURCE_DIR}/daemon/debian/conffiles ${PROJECT_SOURCE_DIR}/daemon/debian/postinst
    ${PROJECT_SOURCE_DIR}/daemon/debian/prerm ${PROJECT_SOURCE_DIR}/daemon/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
set(CPACK_OUTPUT_FILE_PREFIX ${PROJECT_BINARY_DIR}/packages)
# Only the daemon component: install() rules other modules may add (tools, the simulator) do
# not belong on the robot.
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL daemon)
set(CPACK_DEBIAN_DAEMON_PACKAGE_NAME doa-slamd)
set(CPACK_DEBIAN_DAEMON_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_DAEMON_PACKAGE_CONTROL_EXTRA ${CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA})
include(CPack)
