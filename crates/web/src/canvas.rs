//! Blitting a rendered pixmap onto a 2D canvas.

use tiny_skia::Pixmap;
use wasm_bindgen::{Clamped, JsCast, JsValue};
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement, ImageData};

use super::error::{context, ShellError};

/// The 2D context of `canvas`.
pub fn context_2d(canvas: &HtmlCanvasElement) -> Result<CanvasRenderingContext2d, ShellError> {
    canvas
        .get_context("2d")
        .map_err(context("could not get the canvas's 2D context"))?
        .ok_or(ShellError::new("this browser gives no 2D canvas context"))?
        .dyn_into::<CanvasRenderingContext2d>()
        .map_err(|_| ShellError::new("the canvas context is not a 2D context"))
}

/// Copies `pixmap` to the canvas's top-left corner as straight-alpha RGBA, reusing `buffer`.
pub fn blit(ctx: &CanvasRenderingContext2d, pixmap: &Pixmap, buffer: &mut Vec<u8>) -> Result<(), ShellError> {
    sonarmap_render::to_straight_rgba(pixmap, buffer);
    let image =
        ImageData::new_with_u8_clamped_array_and_sh(Clamped(buffer.as_slice()), pixmap.width(), pixmap.height())
            .map_err(context("could not make an ImageData for the map"))?;
    ctx.put_image_data(&image, 0.0, 0.0).map_err(context("could not draw the map on the canvas"))
}

/// Sets the canvas's backing size in device pixels when it differs; true when it changed.
pub fn set_backing_size(canvas: &HtmlCanvasElement, width: u32, height: u32) -> bool {
    if canvas.width() == width && canvas.height() == height {
        return false;
    }
    canvas.set_width(width);
    canvas.set_height(height);
    true
}

/// Reads back the canvas's pixels (for tests and diagnostics).
pub fn read_back(ctx: &CanvasRenderingContext2d, width: u32, height: u32) -> Result<Vec<u8>, JsValue> {
    Ok(ctx.get_image_data(0.0, 0.0, f64::from(width), f64::from(height))?.data().0)
}
