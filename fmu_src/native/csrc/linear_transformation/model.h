/* LinearTransformation: no state. */
#ifndef LINEAR_TRANSFORMATION_MODEL_H
#define LINEAR_TRANSFORMATION_MODEL_H
typedef struct { int unused; } ModelState;
typedef struct { int unused; } ModelStatic;
#endif
