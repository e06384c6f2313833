// Gouraud colours lit ahead of the draw (PRELIT): shaders/light_vertices.comp evaluates
// shade() for every vertex of an object into lit[], local.vert reads them back by vertex
// index. Per vertex, LIT_STRIDE vec4 in this order: the front colour, the back colour (with
// TWO_SIDED), then with SEPARATE_SPECULAR the front and back secondary colours (rgb, a = 0).
// An object's vertices start at vec4 objects[i].lights.y * LIT_STRIDE (src/raster/prelit.rs).

#ifdef TWO_SIDED
const uint LIT_SIDES = 2u;
#else
const uint LIT_SIDES = 1u;
#endif
#ifdef SEPARATE_SPECULAR
const uint LIT_STRIDE = 2u * LIT_SIDES;
#else
const uint LIT_STRIDE = LIT_SIDES;
#endif
const uint LIT_FRONT = 0u;
const uint LIT_BACK = 1u;
const uint LIT_FRONT_SECONDARY = LIT_SIDES;
const uint LIT_BACK_SECONDARY = LIT_SIDES + 1u;
