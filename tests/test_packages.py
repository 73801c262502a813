"""Package directories of a URDF (gid_pin/dynamics/packages.py): a ROS package by its package.xml, a mesh package by
its name, never a bare ancestor nor a directory too wide."""

from __future__ import annotations

from pathlib import Path

import pytest

import gid_pin as gp
from gid_pin.dynamics.packages import package_dirs_for, too_wide


def _package(root, name: str, xml: bool):
    """A ROS-style package root/name with urdf/arm.urdf (the RP arm) and meshes/part.stl."""
    from conftest import RP_URDF

    pkg = root / name
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    if xml:
        (pkg / "package.xml").write_text(f"<package format='3'><name>{name}</name></package>")
    (pkg / "meshes" / "part.stl").write_text(STL)
    urdf = pkg / "urdf" / "arm.urdf"
    urdf.write_text(RP_URDF.read_text())
    return pkg, urdf


STL = ("solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.1 0 0\nvertex 0 0.1 0\nendloop\nendfacet\n"
       "endsolid s\n")


def test_a_ros_package_above_the_urdf_is_its_package_directory(tmp_path):
    pkg, urdf = _package(tmp_path, "my_arm_description", xml=True)
    dirs = package_dirs_for(urdf)
    assert dirs[0] == pkg.resolve() and tmp_path.resolve() not in dirs  # the package, not its parent


def test_a_directory_named_after_a_mesh_package_is_a_package_only_with_its_package_xml(tmp_path):
    """A URDF naming an ancestor in a package:// URI (package://<ancestor's name>/secret.obj) does not make it a
    mesh root: without a package.xml it is no package, whatever the URIs say (issue "Hostile input, round 3")."""
    pkg, urdf = _package(tmp_path, "arm_meshes", xml=False)
    assert pkg.resolve() not in package_dirs_for(urdf)
    assert pkg.resolve() not in package_dirs_for(urdf, packages={"arm_meshes"})  # the URI alone is not enough
    (pkg / "package.xml").write_text("<package format='3'><name>arm_meshes</name></package>")
    assert package_dirs_for(urdf, packages={"arm_meshes"})[0] == pkg.resolve()


def test_an_outer_package_is_a_root_only_where_the_urdf_names_it(tmp_path):
    outer = tmp_path / "ws"
    outer.mkdir()
    (outer / "package.xml").write_text("<package/>")
    pkg, urdf = _package(outer, "inner", xml=True)
    assert package_dirs_for(urdf)[0] == pkg.resolve() and outer.resolve() not in package_dirs_for(urdf)
    assert outer.resolve() in package_dirs_for(urdf, packages={"ws"})


def test_package_directories_are_never_bare_ancestors_nor_too_wide(tmp_path):
    urdf = tmp_path / "a" / "b" / "arm.urdf"
    urdf.parent.mkdir(parents=True)
    urdf.write_text("<robot/>")
    dirs = package_dirs_for(urdf)
    assert not any(urdf.resolve().is_relative_to(d) for d in dirs)  # no ancestor of the URDF is a package
    for d in ("/", "/tmp", "/home", "/root", "/home/someone", str(Path.home())):
        assert too_wide(Path(d)), d
    assert not too_wide(tmp_path)
    (tmp_path / "package.xml").write_text("<package/>")
    assert package_dirs_for(urdf)[0] == tmp_path.resolve()  # a package.xml above: that package
    with pytest.raises(gp.ParameterError, match=r"package_dirs\[0\]: expected a package's directory, not /"):
        package_dirs_for(urdf, named=["/"])
    with pytest.raises(gp.ParameterError, match=r"package_dirs\[0\]: expected an existing directory"):
        package_dirs_for(urdf, named=[tmp_path / "nowhere"])


