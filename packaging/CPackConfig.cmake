# Installation layout and the Debian package. The binary finds its resources relative to itself
# (bin/../share/strand-studio/resources), so the package is relocatable.
include(GNUInstallDirs)
install(TARGETS strand-studio RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/resources/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/strand-studio/resources)
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/packaging/strand-studio.desktop
        DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/resources/icons/strand-studio.png
        DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/256x256/apps)

set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "strand-studio")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "Strand Studio developers <strand-studio@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Desktop studio to capture, groom, fit and animate hair")
set(CPACK_DEBIAN_PACKAGE_SECTION "graphics")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
include(CPack)
