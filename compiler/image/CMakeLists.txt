# Images: decoding (PNG, JPEG, BMP, PCX, TGA), mipmaps, and the sky's image-based lighting.
add_library(diorama_image STATIC image.cpp image_pcx.cpp image_bmp_tga.cpp ibl.cpp)
target_link_libraries(diorama_image PUBLIC diorama_base PRIVATE diorama_warnings diorama_png diorama_jpeg PkgConfig::STB)
