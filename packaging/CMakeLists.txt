# Install layout and the Debian package.
#
# `cmake --install build [--prefix P]` puts gtri.imageio.so in
# P/<libdir>/OpenImageIO-<major>.<minor>/plugins (the plugin binary is tied to
# the OIIO minor version); point OIIO_LIBRARY_PATH or plugin_searchpath at it.
# `cpack -G DEB` (in the build directory) also ships /etc/profile.d/gtri.sh,
# so login shells find the plugin with nothing to set.
include(GNUInstallDirs)
set(GTRI_OIIO_SERIES "${OpenImageIO_VERSION_MAJOR}.${OpenImageIO_VERSION_MINOR}")
set(GTRI_PLUGIN_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/OpenImageIO-${GTRI_OIIO_SERIES}/plugins"
    CACHE STRING "Where the plugin is installed, relative to the prefix")
install(TARGETS gtri_imageio LIBRARY DESTINATION "${GTRI_PLUGIN_INSTALL_DIR}" COMPONENT plugin)
install(FILES "${CMAKE_SOURCE_DIR}/README.md" "${CMAKE_SOURCE_DIR}/docs/FORMAT.md"
        DESTINATION "${CMAKE_INSTALL_DOCDIR}" COMPONENT plugin)

# The package installs under /usr; the profile script names that directory.
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(GTRI_PLUGIN_FULL_DIR "${CPACK_PACKAGING_INSTALL_PREFIX}/${GTRI_PLUGIN_INSTALL_DIR}")
configure_file(gtri-profile.sh.in "${CMAKE_CURRENT_BINARY_DIR}/gtri.sh" @ONLY)
# Only the package writes to /etc: a plain `cmake --install` leaves it alone.
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/gtri.sh" DESTINATION /etc/profile.d
        COMPONENT profile EXCLUDE_FROM_ALL)

set(CPACK_PACKAGE_NAME "gtri")
set(CPACK_PACKAGE_VENDOR "gtri developers")
set(CPACK_PACKAGE_CONTACT "gtri developers <gtri@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "OpenImageIO plugin for the .gtri anisotropic-triangulation image codec")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_COMPONENTS_ALL plugin profile)
set(CPACK_DEB_COMPONENT_INSTALL ON)  # per-component install, so the EXCLUDE_FROM_ALL profile is packed
set(CPACK_COMPONENTS_GROUPING ALL_COMPONENTS_IN_ONE)  # ... into one package
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libopenimageio${GTRI_OIIO_SERIES}")
set(CPACK_DEBIAN_PACKAGE_SECTION "graphics")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/conffiles" "/etc/profile.d/gtri.sh\n")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${CMAKE_CURRENT_BINARY_DIR}/conffiles")
include(CPack)
