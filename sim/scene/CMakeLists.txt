find_package(TinyGLTF REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(tof_scene
  scene.cpp
  gltf_prepass.cpp
  gltf_loader.cpp
  gltf_mesh.cpp
  gltf_materials.cpp
)
add_library(tof::scene ALIAS tof_scene)
target_include_directories(tof_scene PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tof_scene PUBLIC glm::glm PRIVATE tof::conventions TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json $<BUILD_INTERFACE:tof_warnings>)
set_target_properties(tof_scene PROPERTIES EXPORT_NAME scene)
