/*
 * feather.sl: surface shader for the barbs and rachises that feather_detail
 * emits as RiCurves (RenderMan Shading Language, RISpec 3.2 part II).
 *
 * After Hanson and Bruderlin's fur shader and Goldman's fake fur. The same
 * model, with the same names and defaults, is feathers::shading in C++
 * (include/feathers/core/shading.h), which the preview renders with and the
 * tests check by hand; docs/shading.md gives the equations.
 *
 * Primitive variables it reads (feather_detail emits them):
 *   "uniform color Cs"       the barb's colour (or "varying color Cs")
 *   "varying normal N"       ribbon normal of barbs that lie in the vane
 *   "uniform normal Nskin"   the skin normal at the feather's follicle
 *   "varying float s"        along a barb, 0 at its root to 1 at its tip
 *   "varying float t"        the rachis parameter of the barb's root
 * On RiCurves, v runs along each curve (0 at its first vertex) and u across
 * its width; dPdv is the curve's tangent.
 */

surface feather(
    float Ka = 1;
    float Kd = 0.8;
    float Ks = 0.12;
    float roughness = 0.2;
    float fibrediffuse = 0.3;
    color specularcolor = color(1, 1, 1);
    color rootcolor = color(1, 1, 1);
    color tipcolor = color(0.25, 0.25, 0.25);
    float tipfadestart = 0.3;
    float tipfadeend = 1;
    float specbandstart = 0.25;
    float specbandend = 0.85;
    float specbandfade = 0.15;
    string texturename = "";
    varying normal Nskin = normal(0, 0, 0);)
{
    vector T = normalize(dPdv);
    vector V = -normalize(I);

    /* The shading normal: the curve's own normal toward the viewer, blended
     * with the skin normal the more, the closer the fibre runs to it. */
    normal Nf = faceforward(normalize(N), I);
    normal Nshade = Nf;
    if ((Nskin . Nskin) > 0) {
        normal Ns = normalize(Nskin);
        float w = clamp((T . Ns), 0, 1);
        normal Nb = (1 - w) * Nf + w * Ns;
        if ((Nb . Nb) > 1e-12)
            Nshade = normalize(Nb);
        else
            Nshade = Ns;
    }

    /* Low specular, only in a band of v. */
    float band = smoothstep(specbandstart, specbandstart + specbandfade, v) *
                 (1 - smoothstep(specbandend - specbandfade, specbandend, v));

    /* Cs dominates at the root and fades toward the dark tip colour. */
    color base = Cs * mix(rootcolor, tipcolor, smoothstep(tipfadestart, tipfadeend, v));
    if (texturename != "")
        base *= color texture(texturename, s, t);

    color diff = 0;
    color spec = 0;
    float tv = (T . V);
    float sintv = sqrt(max(0, 1 - tv * tv));
    /* Every light, whatever its side: the fibre terms fade smoothly with the
     * attenuation instead of being cut at the horizon of Nshade. */
    illuminance(P) {
        vector Ln = normalize(L);
        float nl = (Nshade . Ln);
        float tl = (T . Ln);
        float sintl = sqrt(max(0, 1 - tl * tl));
        float atten = 0.5 + 0.5 * nl;
        diff += Cl * ((1 - fibrediffuse) * max(0, nl) + fibrediffuse * sintl * atten);
        spec += Cl * pow(max(0, sintl * sintv - tl * tv), 1 / roughness) * atten;
    }

    Oi = Os;
    Ci = Oi * (base * (Ka * ambient() + Kd * diff) + specularcolor * (Ks * band) * spec);
}
