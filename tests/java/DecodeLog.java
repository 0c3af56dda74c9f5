// Decodes every event of an LCM log with the project's Java types, finding each
// message's class by its fingerprint the way lcm-spy does. Exits 1 when any event of a
// sonarfleet channel cannot be decoded, so a C++/Java type mismatch shows up in tests.
//   java -cp lcm.jar:sonarfleet-types.jar:. DecodeLog LOG JAR
import java.io.DataInputStream;
import java.io.ByteArrayInputStream;
import java.io.EOFException;
import java.lang.reflect.Constructor;
import java.util.Enumeration;
import java.util.HashMap;
import java.util.Map;
import java.util.TreeMap;
import java.util.jar.JarEntry;
import java.util.jar.JarFile;
import lcm.logging.Log;

public class DecodeLog {
  public static void main(String[] args) throws Exception {
    Map<Long, Class<?>> byFingerprint = new HashMap<>();
    try (JarFile jar = new JarFile(args[1])) {
      for (Enumeration<JarEntry> e = jar.entries(); e.hasMoreElements();) {
        String name = e.nextElement().getName();
        if (!name.startsWith("sonarfleet/") || !name.endsWith(".class")) continue;
        Class<?> c = Class.forName(name.replace('/', '.').replace(".class", ""));
        byFingerprint.put(c.getField("LCM_FINGERPRINT").getLong(null), c);
      }
    }
    Log log = new Log(args[0], "r");
    Map<String, int[]> perChannel = new TreeMap<>();  // {decoded, failed}
    int failed = 0;
    while (true) {
      Log.Event ev;
      try {
        ev = log.readNext();
      } catch (EOFException eof) {
        break;
      }
      if (ev.channel.equals("LCM_SELF_TEST")) continue;  // LCM's own loopback probe
      int[] counts = perChannel.computeIfAbsent(ev.channel, k -> new int[2]);
      long fingerprint = new DataInputStream(new ByteArrayInputStream(ev.data)).readLong();
      Class<?> c = byFingerprint.get(fingerprint);
      try {
        if (c == null) throw new Exception("no class with fingerprint " + Long.toHexString(fingerprint));
        Constructor<?> ctor = c.getConstructor(byte[].class);
        ctor.newInstance((Object) ev.data);
        counts[0]++;
      } catch (Exception ex) {
        counts[1]++;
        if (failed++ < 5) System.err.println(ev.channel + ": " + ex);
      }
    }
    for (Map.Entry<String, int[]> e : perChannel.entrySet())
      System.out.println(e.getKey() + " decoded " + e.getValue()[0] + " failed " + e.getValue()[1]);
    System.out.println(byFingerprint.size() + " types, " + perChannel.size() + " channels, " + failed + " undecodable");
    System.exit(failed == 0 && !perChannel.isEmpty() ? 0 : 1);
  }
}
