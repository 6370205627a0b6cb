# Each subfolder with a CMakeLists.txt is one component.
rapport_add_component_subdirectories()
