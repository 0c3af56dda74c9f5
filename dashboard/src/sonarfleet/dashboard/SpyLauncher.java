package sonarfleet.dashboard;

import java.awt.Component;
import java.awt.Container;
import java.awt.Frame;
import java.io.PrintWriter;
import java.util.ArrayList;
import java.util.List;
import javax.swing.JDesktopPane;
import javax.swing.JTable;
import javax.swing.SwingUtilities;
import javax.swing.Timer;
import javax.swing.table.TableModel;

/**
 * Starts lcm.spy.Spy (what Debian's lcm-spy script does, without its -Xincgc that Java 17
 * rejects) and optionally: --fleet-view opens the fleet view plugin at start; --report FILE
 * writes lcm-spy's channel table (tab-separated, as shown) to FILE every second; --exit-after S
 * quits after S seconds. Every other argument goes to lcm-spy (-l URL).
 */
public final class SpyLauncher {
  private SpyLauncher() {}

  public static void main(String[] args) throws Exception {
    boolean fleetView = false;
    String report = null;
    double exitAfter = 0;
    List<String> rest = new ArrayList<>();
    for (int i = 0; i < args.length; ++i) {
      switch (args[i]) {
        case "--fleet-view": fleetView = true; break;
        case "--report": report = args[++i]; break;
        case "--exit-after": exitAfter = Double.parseDouble(args[++i]); break;
        default: rest.add(args[i]);
      }
    }
    lcm.spy.Spy.main(rest.toArray(new String[0]));
    final boolean openView = fleetView;
    final String reportPath = report;
    SwingUtilities.invokeLater(() -> {
      if (openView) {
        // What lcm-spy does when a plugin is chosen from a channel's popup menu: a new frame
        // with a desktop pane, handed to the plugin's action.
        javax.swing.JFrame frame = new javax.swing.JFrame("Sonarfleet fleet view");
        JDesktopPane desktop = new JDesktopPane();
        frame.add(desktop);
        frame.setSize(1000, 700);
        frame.setLocation(260, 80);
        frame.setVisible(true);
        new FleetViewPlugin().getAction(desktop, new lcm.spy.ChannelData()).actionPerformed(null);
      }
      if (reportPath != null) new Timer(1000, e -> writeReport(reportPath)).start();
    });
    if (exitAfter > 0) {
      Thread.sleep((long) (exitAfter * 1000));
      if (reportPath != null) SwingUtilities.invokeAndWait(() -> writeReport(reportPath));
      System.exit(0);
    }
  }

  static <T> T find(Class<T> cls) {
    for (Frame f : Frame.getFrames()) {
      T t = find(f, cls);
      if (t != null) return t;
    }
    return null;
  }

  private static <T> T find(Component c, Class<T> cls) {
    if (cls.isInstance(c)) return cls.cast(c);
    if (c instanceof Container) {
      for (Component child : ((Container) c).getComponents()) {
        T t = find(child, cls);
        if (t != null) return t;
      }
    }
    return null;
  }

  private static void writeReport(String path) {
    JTable table = find(JTable.class);
    if (table == null) return;
    TableModel m = table.getModel();
    try (PrintWriter w = new PrintWriter(path + ".tmp")) {
      List<String> cols = new ArrayList<>();
      for (int c = 0; c < m.getColumnCount(); ++c) cols.add(m.getColumnName(c));
      w.println(String.join("\t", cols));
      for (int r = 0; r < m.getRowCount(); ++r) {
        List<String> row = new ArrayList<>();
        for (int c = 0; c < m.getColumnCount(); ++c) row.add(String.valueOf(m.getValueAt(r, c)).trim());
        w.println(String.join("\t", row));
      }
    } catch (java.io.IOException e) {
      System.err.println("fleet-spy: --report " + path + ": " + e.getMessage());
      return;
    }
    new java.io.File(path + ".tmp").renameTo(new java.io.File(path));
  }
}
