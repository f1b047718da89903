# The doa-slamd Debian package (CPack DEB), for the build's architecture: arm64 from the
# aarch64 cross build, amd64 natively. `make package` (toolchain/make-packages) builds both and
# checks them with lintian. Contents: the stripped binaries (daemon/CMakeLists.txt installs them;
# their debug symbols go to the doa-slamd-dbgsym package), their man pages, the unit, the
# configuration as a conffile under /etc/doa-slamd/, models under /usr/share/doa-slamd/models/,
# the board bring-up files under /usr/share/doa-slamd/firmware/, the README, the changelog and
# the copyright file. The postinst creates the doa-slamd system user and enables the service.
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

# Generated at package time by daemon/debian/make-package-docs (the doa-package-docs target,
# which toolchain/make-packages builds before cpack): the changelog, the copyright file from
# LICENSE, and the man pages from the binaries' --help (run under the cross build's emulator).
set(DOA_PACKAGE_DOCS ${PROJECT_BINARY_DIR}/package-docs)
if(TARGET doa-slamd AND TARGET doa-slamctl)
  add_custom_command(
    OUTPUT ${DOA_PACKAGE_DOCS}/changelog.gz ${DOA_PACKAGE_DOCS}/copyright
           ${DOA_PACKAGE_DOCS}/doa-slamd.1.gz ${DOA_PACKAGE_DOCS}/doa-slamctl.1.gz
    COMMAND ${PROJECT_SOURCE_DIR}/daemon/debian/make-package-docs ${DOA_PACKAGE_DOCS}
            ${PROJECT_VERSION} $<TARGET_FILE:doa-slamd> $<TARGET_FILE:doa-slamctl>
            ${CMAKE_CROSSCOMPILING_EMULATOR}
    DEPENDS doa-slamd doa-slamctl ${PROJECT_SOURCE_DIR}/daemon/debian/make-package-docs
            ${PROJECT_SOURCE_DIR}/daemon/debian/changelog ${PROJECT_SOURCE_DIR}/LICENSE
            ${PROJECT_SOURCE_DIR}/daemon/debian/doa-slamd.h2m
            ${PROJECT_SOURCE_DIR}/daemon/debian/doa-slamctl.h2m
    COMMENT "doa-slamd package: changelog, copyright, man pages"
    VERBATIM)
  add_custom_target(doa-package-docs
    DEPENDS ${DOA_PACKAGE_DOCS}/changelog.gz ${DOA_PACKAGE_DOCS}/copyright
            ${DOA_PACKAGE_DOCS}/doa-slamd.1.gz ${DOA_PACKAGE_DOCS}/doa-slamctl.1.gz)
endif()
install(FILES ${DOA_PACKAGE_DOCS}/changelog.gz ${DOA_PACKAGE_DOCS}/copyright
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/doa-slamd COMPONENT daemon)
install(FILES ${DOA_PACKAGE_DOCS}/doa-slamd.1.gz ${DOA_PACKAGE_DOCS}/doa-slamctl.1.gz
        DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT daemon)

if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(DOA_DEB_ARCH arm64)
else()
  set(DOA_DEB_ARCH amd64)
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME doa-slamd)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "doa-slam developers <doa-slam@users.noreply.github.com>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "2D lidar SLAM daemon with a learned degeneracy factor")
# The extended description (a component package reads it from the component's variable); the
# line breaks are the control file's (lintian wants lines of at most 80 characters).
set(CPACK_COMPONENT_DAEMON_DESCRIPTION
    "doa-slamd reads an LSlidar M10P lidar on a serial port and AgileX wheel
odometry on CAN, runs a GMapping-style Rao-Blackwellised particle filter whose
scan-matched cloud is pulled back toward the odometry by the DOA degeneracy
factor (a small trained network), and publishes the pose, a status and the
map (PGM + YAML) on a Unix socket. doa-slamctl queries it and asks for map
saves.

The package holds the systemd unit, the configuration, the trained agent and
the Raspberry Pi bring-up files (boot fragments, udev rules, can0 set-up).")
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
# The postinst calls groupadd and useradd (deb-systemd-helper and deb-systemd-invoke come with
# init-system-helpers, an essential package).
string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS ", passwd")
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
# Stripped binaries (strip from the cross build for arm64); their debug symbols go to
# doa-slamd-dbgsym_VERSION_ARCH.deb under /usr/lib/debug/.build-id/ (where gdb looks them up),
# built by the doa-dbgsym-package target from the unstripped binaries of the build tree, which
# toolchain/make-packages compiles with -g. (CPack's own CPACK_DEBIAN_DEBUGINFO_PACKAGE writes
# an md5sums file with absolute paths and no doc directory: lintian rejects it.)
set(CPACK_STRIP_FILES ON)
if(TARGET doa-slamd AND TARGET doa-slamctl)
  set(DOA_DBGSYM_DEB
      ${PROJECT_BINARY_DIR}/packages/doa-slamd-dbgsym_${PROJECT_VERSION}_${DOA_DEB_ARCH}.deb)
  add_custom_target(doa-dbgsym-package
    COMMAND ${PROJECT_SOURCE_DIR}/daemon/debian/make-dbgsym-package ${DOA_DBGSYM_DEB}
            ${PROJECT_VERSION} ${DOA_DEB_ARCH} ${CPACK_PACKAGE_CONTACT} ${CMAKE_OBJCOPY}
            ${CMAKE_READELF} $<TARGET_FILE:doa-slamd> $<TARGET_FILE:doa-slamctl>
    DEPENDS doa-slamd doa-slamctl
    COMMENT "doa-slamd-dbgsym package"
    VERBATIM)
endif()
include(CPack)
