# The Blender add-on as the zip Blender installs (Edit > Preferences > Add-ons >
# Install...): lidcal_rig/ with its Python files, stored with a fixed time so
# that the zip is the same bytes for the same sources.
file(GLOB LIDCAL_ADDON_SOURCES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/lidcal_rig/*.py)
list(SORT LIDCAL_ADDON_SOURCES)
set(LIDCAL_ADDON_ZIP ${CMAKE_CURRENT_BINARY_DIR}/lidcal_rig.zip)
set(LIDCAL_ADDON_ZIP ${LIDCAL_ADDON_ZIP} PARENT_SCOPE)
add_custom_command(
  OUTPUT ${LIDCAL_ADDON_ZIP}
  COMMAND ${CMAKE_COMMAND} -E tar cf ${LIDCAL_ADDON_ZIP} --format=zip "--mtime=2000-01-01 00:00:00 UTC"
          -- ${LIDCAL_ADDON_SOURCES}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  DEPENDS ${LIDCAL_ADDON_SOURCES}
  COMMENT "Zipping the Blender add-on lidcal_rig"
  VERBATIM)
add_custom_target(blender_addon ALL DEPENDS ${LIDCAL_ADDON_ZIP})
install(FILES ${LIDCAL_ADDON_ZIP} DESTINATION ${CMAKE_INSTALL_DATADIR}/lidcal/blender)
