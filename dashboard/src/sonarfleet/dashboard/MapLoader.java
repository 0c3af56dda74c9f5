package sonarfleet.dashboard;

import java.awt.image.BufferedImage;
import java.io.File;
import java.io.IOException;
import java.nio.file.Files;
import java.util.List;
import javax.imageio.ImageIO;

/** Reads a ROS map_server YAML map (image: PNG or PGM) as sonarfleet's tools write it. */
public final class MapLoader {
  private MapLoader() {}

  /** The map, or an IOException naming the file and what is wrong. */
  public static GridMap load(String yamlPath) throws IOException {
    File yaml = new File(yamlPath);
    List<String> lines = Files.readAllLines(yaml.toPath());
    String image = null;
    double resolution = Double.NaN;
    double ox = Double.NaN;
    double oy = Double.NaN;
    int negate = 0;
    double occupied = 0.65;
    double free = 0.196;
    for (int i = 0; i < lines.size(); ++i) {
      String l = lines.get(i).replaceAll("#.*", "").trim();
      if (l.isEmpty()) continue;
      int colon = l.indexOf(':');
      if (colon < 0) throw new IOException(yamlPath + ":" + (i + 1) + ": not 'key: value'");
      String key = l.substring(0, colon).trim();
      String value = l.substring(colon + 1).trim();
      try {
        switch (key) {
          case "image": image = value.replaceAll("^[\"']|[\"']$", ""); break;
          case "resolution": resolution = Double.parseDouble(value); break;
          case "origin": {
            String[] p = value.replaceAll("[\\[\\]]", "").split(",");
            if (p.length != 3) throw new IOException(yamlPath + ":" + (i + 1) + ": origin needs [x, y, theta]");
            ox = Double.parseDouble(p[0].trim());
            oy = Double.parseDouble(p[1].trim());
            break;
          }
          case "negate": negate = Integer.parseInt(value); break;
          case "occupied_thresh": occupied = Double.parseDouble(value); break;
          case "free_thresh": free = Double.parseDouble(value); break;
          default: break;  // mode, sonarfleet_format_version: not needed to draw
        }
      } catch (NumberFormatException e) {
        throw new IOException(yamlPath + ":" + (i + 1) + ": " + key + ": not a number: " + value);
      }
    }
    if (image == null || Double.isNaN(resolution) || Double.isNaN(ox)) {
      throw new IOException(yamlPath + ": needs image, resolution and origin");
    }
    File imageFile = new File(image);
    if (!imageFile.isAbsolute()) imageFile = new File(yaml.getAbsoluteFile().getParentFile(), image);
    BufferedImage img = imageFile.getName().endsWith(".pgm") ? readPgm(imageFile) : ImageIO.read(imageFile);
    if (img == null) throw new IOException(imageFile + ": not an image ImageIO can read");
    int w = img.getWidth();
    int h = img.getHeight();
    byte[] cells = new byte[w * h];
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        int g = img.getRGB(x, y) & 0xff;
        double p = negate != 0 ? g / 255.0 : (255 - g) / 255.0;
        byte v = p > occupied ? (byte) 100 : p < free ? (byte) 0 : (byte) -1;
        cells[(h - 1 - y) * w + x] = v;  // image rows are top first; the grid's row 0 is at the bottom
      }
    }
    return new GridMap(w, h, resolution, ox, oy, cells, yamlPath);
  }

  private static BufferedImage readPgm(File f) throws IOException {
    byte[] b = Files.readAllBytes(f.toPath());
    int[] pos = {0};
    String magic = token(b, pos);
    if (!magic.equals("P5")) throw new IOException(f + ": only binary PGM (P5) is supported, not " + magic);
    int w = Integer.parseInt(token(b, pos));
    int h = Integer.parseInt(token(b, pos));
    int max = Integer.parseInt(token(b, pos));
    pos[0]++;  // the single whitespace after maxval
    if (max > 255 || b.length - pos[0] < w * h) throw new IOException(f + ": truncated or 16-bit PGM");
    BufferedImage img = new BufferedImage(w, h, BufferedImage.TYPE_INT_RGB);
    for (int i = 0; i < w * h; ++i) {
      int g = (b[pos[0] + i] & 0xff) * 255 / max;
      img.setRGB(i % w, i / w, (g << 16) | (g << 8) | g);
    }
    return img;
  }

  private static String token(byte[] b, int[] pos) throws IOException {
    StringBuilder s = new StringBuilder();
    while (pos[0] < b.length) {
      char c = (char) b[pos[0]];
      if (c == '#') {
        while (pos[0] < b.length && b[pos[0]] != '\n') pos[0]++;
      } else if (Character.isWhitespace(c)) {
        if (s.length() > 0) return s.toString();
        pos[0]++;
      } else {
        s.append(c);
        pos[0]++;
      }
    }
    if (s.length() == 0) throw new IOException("PGM header ends early");
    return s.toString();
  }
}
