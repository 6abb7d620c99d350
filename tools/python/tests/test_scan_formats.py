"""pcube's NIfTI reader against nibabel's reading of the same files: Debian's python3-nibabel
ships NIfTI-1, NIfTI-2, 4-D, gzip, scaled and ANALYZE test files (values, shape and spacing must
agree); and pydicom's sample DICOM slices, each a 2-D image that pcube refuses saying so."""
import os

import numpy as np
import pytest

import pcube

nibabel = pytest.importorskip("nibabel")
NIBABEL_DATA = os.path.join(os.path.dirname(nibabel.__file__), "tests", "data")
PYDICOM_DATA = "/usr/lib/python3/dist-packages/pydicom/data/test_files"

# (file, frames to compare): 3-D and 4-D, NIfTI-1 and NIfTI-2, raw and gzip, scaled int16.
NIFTI_FILES = [("anatomical.nii", 1), ("example4d.nii.gz", 2), ("example_nifti2.nii.gz", 2), ("standard.nii.gz", 1),
               ("functional.nii", 3), ("reoriented_anat_moved.nii", 1)]


@pytest.mark.parametrize("name,frames", NIFTI_FILES)
def test_nifti_values_shape_and_spacing_match_nibabel(name, frames):
    path = os.path.join(NIBABEL_DATA, name)
    if not os.path.exists(path):
        pytest.skip(path + " missing")
    image = nibabel.load(path)
    data = np.asanyarray(image.dataobj)  # scl_slope/scl_inter applied, as pcube does
    zooms = image.header.get_zooms()
    for frame in range(frames):
        volume = pcube.read(path, frame=frame)
        expected = data if data.ndim == 3 else data[..., frame]
        # nibabel's (x, y, z) against pcube's numpy view (z, y, x) of the same x-fastest samples.
        got = volume.array.transpose(2, 1, 0)
        assert got.shape == expected.shape
        np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-6 * max(1.0, float(np.abs(expected).max())))
        assert volume.spacing == pytest.approx([abs(z) for z in zooms[:3]])


def test_a_4d_file_refuses_a_frame_it_does_not_hold():
    path = os.path.join(NIBABEL_DATA, "example4d.nii.gz")
    if not os.path.exists(path):
        pytest.skip(path + " missing")
    with pytest.raises(OSError, match=r"--frame 5: the file holds 2 volumes \(0 to 1\)"):
        pcube.read(path, frame=5)


@pytest.mark.parametrize("name", ["CT_small.dcm", "MR_small.dcm", "MR_small_RLE.dcm", "JPEG2000.dcm"])
def test_a_single_dicom_slice_is_refused_as_a_2d_image(name, tmp_path):
    source = os.path.join(PYDICOM_DATA, name)
    if not os.path.exists(source):
        pytest.skip(source + " missing (python3-pydicom)")
    copy = tmp_path / name
    copy.write_bytes(open(source, "rb").read())
    with pytest.raises(OSError, match="is one 2-D image .*pcube renders volumes"):
        pcube.read(str(copy))


def test_a_dicom_series_made_from_a_pydicom_slice_reads_as_pydicom_decodes_it(tmp_path):
    """CT_small.dcm copied into a stack of 4 slices (positions 2.5 mm apart, new instance UIDs):
    pcube's samples are pydicom's pixel_array times Rescale Slope plus Intercept."""
    pydicom = pytest.importorskip("pydicom")
    source = os.path.join(PYDICOM_DATA, "CT_small.dcm")
    if not os.path.exists(source):
        pytest.skip(source + " missing")
    base = pydicom.dcmread(source)
    expected = base.pixel_array.astype(np.float64) * float(base.RescaleSlope) + float(base.RescaleIntercept)
    normal = np.cross(np.array(base.ImageOrientationPatient[:3], float), np.array(base.ImageOrientationPatient[3:], float))
    for k in (2, 0, 3, 1):  # written out of order
        ds = pydicom.dcmread(source)
        ds.ImagePositionPatient = [float(x) for x in np.array(base.ImagePositionPatient, float) + 2.5 * k * normal]
        ds.SOPInstanceUID = base.SOPInstanceUID + "." + str(k + 1)
        ds.file_meta.MediaStorageSOPInstanceUID = ds.SOPInstanceUID
        ds.save_as(str(tmp_path / f"slice{(k * 7) % 5}.dcm"))
    volume = pcube.read(str(tmp_path))
    assert volume.array.shape == (4,) + expected.shape
    for k in range(4):
        np.testing.assert_array_equal(volume.array[k], expected)
    assert volume.spacing[2] == pytest.approx(2.5)
    assert volume.spacing[:2] == pytest.approx([float(base.PixelSpacing[1]), float(base.PixelSpacing[0])])
