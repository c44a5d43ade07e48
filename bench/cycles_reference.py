"""Renders a scene by Blender's Cycles path tracer: a reference this project's code did not make.

Run inside Blender (Debian's `blender` package):

    blender -b --factory-startup --python bench/cycles_reference.py -- \
        scenes/cornell-box.json OUT.exr [--width 256] [--height 256] [--spp 4096]

The scene is read from its JSON (geometry file and camera) and the OBJ and MTL it names: each
face one-sided, diffuse with the MTL's Kd, emitting radiance Ke / pi from its front (Ke is the
emitted radiosity E = pi L); the back of every face absorbs everything. So Cycles solves the same
transport as the radiosity program (a closed scene of ideal diffuse faces), by a different
method and code: paths with next-event estimation, no clamping, no denoising, no adaptive
sampling, 1,024 bounces (Russian roulette keeps it unbiased). The EXR holds linear radiance, as
`radiosity --image X.exr` does; pixel filter: a box of one pixel (the radiosity image's
supersampling).
"""
import argparse
import json
import math
import os
import sys

import bpy
from mathutils import Matrix, Vector


def parse_arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="cycles_reference.py", description=__doc__.splitlines()[0])
    parser.add_argument("scene")
    parser.add_argument("out")
    parser.add_argument("--width", type=int, default=256)
    parser.add_argument("--height", type=int, default=256)
    parser.add_argument("--spp", type=int, default=4096)
    parser.add_argument("--threads", type=int, default=0, help="0: every core")
    parser.add_argument("--seed", type=int, default=1)
    return parser.parse_args(argv)


def records(path):
    """The words of each line of an OBJ or MTL file that holds any, comments left out."""
    with open(path, encoding="utf-8") as f:
        for line in f:
            words = line.split("#", 1)[0].split()
            if words:
                yield words


def read_materials(path):
    """name -> {"Kd": (r, g, b), "Ke": (r, g, b)} from an MTL file."""
    materials, current = {}, None
    for words in records(path):
        if words[0] == "newmtl":
            current = materials.setdefault(words[1], {"Kd": (0.8, 0.8, 0.8), "Ke": (0, 0, 0)})
        elif words[0] in ("Kd", "Ke") and current is not None:
            current[words[0]] = tuple(float(x) for x in words[1:4])
    return materials


def read_obj(path):
    """(vertices, faces as (vertex indices, material name), material library paths)."""
    vertices, faces, libraries, material = [], [], [], None
    for words in records(path):
        if words[0] == "v":
            vertices.append(tuple(float(x) for x in words[1:4]))
        elif words[0] == "f":
            indices = []
            for w in words[1:]:
                i = int(w.split("/")[0])
                indices.append(i - 1 if i > 0 else len(vertices) + i)
            faces.append((indices, material))
        elif words[0] == "usemtl":
            material = words[1]
        elif words[0] == "mtllib":
            libraries.append(os.path.join(os.path.dirname(path), " ".join(words[1:])))
    return vertices, faces, libraries


def one_sided_material(name, kd, ke):
    """Front: diffuse Kd plus emitted radiance Ke / pi. Back: black (absorbs, emits nothing)."""
    material = bpy.data.materials.new(name)
    material.use_nodes = True
    nodes, links = material.node_tree.nodes, material.node_tree.links
    nodes.clear()
    output = nodes.new("ShaderNodeOutputMaterial")
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (*kd, 1.0)
    front = diffuse.outputs["BSDF"]
    if any(c > 0 for c in ke):
        emission = nodes.new("ShaderNodeEmission")
        emission.inputs["Color"].default_value = (*(c / math.pi for c in ke), 1.0)
        emission.inputs["Strength"].default_value = 1.0
        add = nodes.new("ShaderNodeAddShader")
        links.new(diffuse.outputs["BSDF"], add.inputs[0])
        links.new(emission.outputs["Emission"], add.inputs[1])
        front = add.outputs["Shader"]
    black = nodes.new("ShaderNodeBsdfDiffuse")
    black.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    geometry = nodes.new("ShaderNodeNewGeometry")
    mix = nodes.new("ShaderNodeMixShader")
    links.new(geometry.outputs["Backfacing"], mix.inputs["Fac"])
    links.new(front, mix.inputs[1])
    links.new(black.outputs["BSDF"], mix.inputs[2])
    links.new(mix.outputs["Shader"], output.inputs["Surface"])
    return material


def look_at(eye, target, up):
    """The camera's world matrix: Blender cameras look down their local -Z with +Y up."""
    eye, target, up = Vector(eye), Vector(target), Vector(up)
    forward = (target - eye).normalized()
    right = forward.cross(up).normalized()
    true_up = right.cross(forward)
    rotation = Matrix((right, true_up, -forward)).transposed()
    matrix = rotation.to_4x4()
    matrix.translation = eye
    return matrix


def main():
    args = parse_arguments()
    with open(args.scene, encoding="utf-8") as f:
        scene_file = json.load(f)
    obj_path = os.path.join(os.path.dirname(args.scene), scene_file["geometry"])
    vertices, faces, libraries = read_obj(obj_path)
    materials = {}
    for library in libraries:
        materials.update(read_materials(library))

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    mesh = bpy.data.meshes.new("geometry")
    mesh.from_pydata(vertices, [], [indices for indices, _ in faces])
    names = sorted({m for _, m in faces if m is not None})
    for name in names:
        m = materials.get(name, {"Kd": (0.8, 0.8, 0.8), "Ke": (0, 0, 0)})
        mesh.materials.append(one_sided_material(name, m["Kd"], m["Ke"]))
    for polygon, (_, name) in zip(mesh.polygons, faces):
        polygon.material_index = names.index(name) if name in names else 0
    mesh.update()
    scene.collection.objects.link(bpy.data.objects.new("geometry", mesh))

    camera_settings = scene_file["camera"]
    camera_data = bpy.data.cameras.new("camera")
    camera_data.sensor_fit = "VERTICAL"
    camera_data.angle_y = math.radians(camera_settings.get("fov_deg", 45.0))
    camera_data.clip_start = 1e-3
    camera_data.clip_end = 1e7
    camera = bpy.data.objects.new("camera", camera_data)
    camera.matrix_world = look_at(camera_settings["eye"], camera_settings["target"],
                                  camera_settings.get("up", [0, 1, 0]))
    scene.collection.objects.link(camera)
    scene.camera = camera

    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    scene.world = world

    scene.render.engine = "CYCLES"
    cycles = scene.cycles
    cycles.device = "CPU"
    cycles.samples = args.spp
    cycles.use_adaptive_sampling = False
    cycles.use_denoising = False
    cycles.seed = args.seed
    cycles.max_bounces = 1024
    cycles.diffuse_bounces = 1024
    cycles.glossy_bounces = 0
    cycles.transmission_bounces = 0
    cycles.volume_bounces = 0
    cycles.transparent_max_bounces = 0
    cycles.caustics_reflective = False
    cycles.caustics_refractive = False
    cycles.sample_clamp_direct = 0.0
    cycles.sample_clamp_indirect = 0.0
    cycles.filter_width = 1.0
    cycles.pixel_filter_type = "BOX"
    scene.render.threads_mode = "FIXED" if args.threads > 0 else "AUTO"
    if args.threads > 0:
        scene.render.threads = args.threads
    scene.render.resolution_x = args.width
    scene.render.resolution_y = args.height
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_mode = "RGB"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = os.path.abspath(args.out)
    bpy.ops.render.render(write_still=True)


main()
