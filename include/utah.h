/* utah.h: the one public header of libutah.  Include it and link libutah.a
 * (pkg-config --static --libs utah).  Modules: core (context, errors, math), image (images,
 * files, diff), scene (meshes, materials, lights, cameras, loading), render, geom
 * (tessellation of patches and surfaces, OBJ output). */
#ifndef UTAH_H
#define UTAH_H
#include "utah/core.h"
#include "utah/image.h"
#include "utah/scene.h"
#include "utah/render.h"
#include "utah/hw.h"
#include "utah/geom.h"
#include "utah/volume.h"
#include "utah/radiosity.h"
#endif
