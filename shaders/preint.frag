#version 120
// Pre-integrated slab (Engel, Kraus, Ertl 2001; vvis manual 6.1.1) on the fixed-function
// vertex stage. The quad lies on the slab's front slice: gl_TexCoord[0] is the texel
// position there, gl_TexCoord[1] the world position. The ray through the fragment meets the
// back slice at world + dir * slab / |dir . axis|; both densities index classify's
// pre-integration table, built for the central ray's segment length delta0. Other rays
// (perspective) cross a different length delta; their opacity is corrected exactly for
// constant extinction, alpha' = 1 - (1 - alpha)^(delta / delta0) (DESIGN section 3), and
// the colour scaled by alpha' / alpha.
uniform sampler2D front_slice;  // density (r) and, when lit, |n.l| (g) and |n.h| (b)
uniform sampler2D back_slice;
uniform sampler2D table_emission;  // rgb: emission, a: opacity; x = back, y = front
uniform sampler2D table_diffuse;
uniform sampler2D table_specular;
uniform sampler2D glossiness;      // r: glossiness over density
uniform vec3 eye;                  // perspective: eye position (world)
uniform vec3 forward;              // orthographic: viewing direction
uniform float perspective;         // 1 or 0
uniform vec3 axis;                 // the stack's normal (one-hot)
uniform vec3 axis_u, axis_v;       // the in-plane axes (one-hot)
uniform vec2 tex_scale, tex_offset;  // texcoord = world(u, v) * scale + offset
uniform float slab;                // distance between the slices along the axis
uniform float delta0;              // the table's segment length
uniform float bins;                // table bins
uniform vec2 density_range;        // the densities of the table's first and last bin
uniform float lit;                 // 1: shade with the lighting terms

// A density's position along the table: bin k at density_range.x + k (density_range.y -
// density_range.x) / (bins - 1), a texel centre.
float table_x(float density) {
    float t = clamp((density - density_range.x) / (density_range.y - density_range.x), 0.0, 1.0);
    return (t * (bins - 1.0) + 0.5) / bins;
}

vec2 table_coord(float front, float back) {
    return vec2(table_x(back), table_x(front));
}

void main() {
    vec3 p = gl_TexCoord[1].xyz;
    vec3 dir = perspective > 0.5 ? normalize(p - eye) : forward;
    float along = max(abs(dot(dir, axis)), 1e-6);
    float delta = slab / along;
    vec3 q = p + dir * delta;
    vec2 back_tc = vec2(dot(q, axis_u), dot(q, axis_v)) * tex_scale + tex_offset;
    vec4 f = texture2D(front_slice, gl_TexCoord[0].xy);
    vec4 b = texture2D(back_slice, back_tc);
    vec2 tc = table_coord(f.r, b.r);
    vec4 ea = texture2D(table_emission, tc);
    vec3 color = ea.rgb;
    if (lit > 0.5) {
        float nl = 0.5 * (f.g + b.g);
        float nh = 0.5 * (f.b + b.b);
        float g = texture2D(glossiness, vec2(table_x(f.r), 0.5)).r;
        color += texture2D(table_diffuse, tc).rgb * nl +
                 texture2D(table_specular, tc).rgb * pow(max(nh, 0.0), g);
    }
    float alpha = ea.a;
    float r = delta / delta0;
    float corrected = 1.0 - pow(max(1.0 - alpha, 0.0), r);
    float scale = alpha > 1e-6 ? corrected / alpha : r;
    gl_FragColor = vec4(color * scale, corrected);
}
