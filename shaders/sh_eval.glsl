/* Real SH basis at a unit direction, the recurrence of src/sh/sh_eval.c in
 * float (CONVENTIONS.md basis, index l (l + 1) + m), into the private array
 * prt_sh_y. Needs SH_ORDER. (A global, not an out parameter: glslang 11
 * emits invalid SPIR-V for spec-constant-sized array parameters.) */
float prt_sh_y[SH_ORDER * SH_ORDER];

void prt_sh_eval(vec3 d)
{
    float c = 1.0, s = 0.0;
    float nmm = 0.28209479177387814;
    for (int m = 0; m < SH_ORDER; m++) {
        if (m > 0) {
            float c2 = c * d.x - s * d.y;
            s = c * d.y + s * d.x;
            c = c2;
            nmm *= sqrt(float(2 * m + 1) / float(2 * m));
        }
        float scale_c = m > 0 ? 1.4142135623730951 * c : 1.0;
        float scale_s = 1.4142135623730951 * s;
        float prev2 = 0.0, prev1 = nmm;
        for (int l = m; l < SH_ORDER; l++) {
            float n;
            if (l == m) {
                n = nmm;
            } else if (l == m + 1) {
                n = sqrt(float(2 * m + 3)) * d.z * nmm;
            } else {
                float a = sqrt(float(4 * l * l - 1) / float(l * l - m * m));
                float b = sqrt(float((l - 1) * (l - 1) - m * m) / float(4 * (l - 1) * (l - 1) - 1));
                n = a * (d.z * prev1 - b * prev2);
            }
            if (l > m) {
                prev2 = prev1;
                prev1 = n;
            }
            prt_sh_y[l * (l + 1) + m] = n * scale_c;
            if (m > 0)
                prt_sh_y[l * (l + 1) - m] = n * scale_s;
        }
    }
}
