#version 450
/* prt view's display pass: one triangle covering the viewport. (Its own
 * copy of background.vert: glslang's generated arrays have external linkage,
 * so one header cannot be included by two files.) */
void main()
{
    vec2 p = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
