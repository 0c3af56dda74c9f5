package sonarfleet.dashboard;

import java.awt.image.BufferedImage;

/** An occupancy grid in the map frame: ROS map_server convention, cell (0,0) at origin. */
public final class GridMap {
  public final int width;
  public final int height;
  public final double resolutionM;
  public final double originX;
  public final double originY;
  /** Row-major from cell (0,0), rows along +y: -1 unknown, 0..100 occupancy percent. */
  public final byte[] cells;
  public final String source;

  public GridMap(int width, int height, double resolutionM, double originX, double originY, byte[] cells,
      String source) {
    if (width <= 0 || height <= 0 || !(resolutionM > 0) || cells.length != width * height) {
      throw new IllegalArgumentException(source + ": bad map geometry " + width + "x" + height + " at "
          + resolutionM + " m with " + cells.length + " cells");
    }
    this.width = width;
    this.height = height;
    this.resolutionM = resolutionM;
    this.originX = originX;
    this.originY = originY;
    this.cells = cells;
    this.source = source;
  }

  public double widthM() { return width * resolutionM; }
  public double heightM() { return height * resolutionM; }

  /** An image with the top row first (image convention): free white, occupied black, unknown grey. */
  public BufferedImage toImage() {
    BufferedImage img = new BufferedImage(width, height, BufferedImage.TYPE_INT_RGB);
    for (int row = 0; row < height; ++row) {
      for (int col = 0; col < width; ++col) {
        int v = cells[row * width + col];
        int rgb;
        if (v < 0) {
          rgb = 0xc8c8d2;
        } else {
          int g = 255 - (int) Math.round(v * 2.55);
          rgb = (g << 16) | (g << 8) | g;
        }
        img.setRGB(col, height - 1 - row, rgb);
      }
    }
    return img;
  }
}
